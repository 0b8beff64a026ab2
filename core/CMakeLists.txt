# Errors and exit codes, TOML config, JSON, PNG, atomic writes, large arrays,
# the bundled data folder.
penrelief_add_library(core
  SOURCES atomic_file.cc big_vector.cc color.cc config.cc data_dir.cc json.cc limits.cc png_io.cc
  PRIVATE tomlplusplus::tomlplusplus PNG::PNG)
