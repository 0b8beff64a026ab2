# The mask, silhouettes and the contour generator, form lines, hachures, the
# skeleton, and the stroke writers.
penrelief_add_library(lines
  SOURCES contour_generator.cc drawing.cc fall_lines.cc hachure_stage.cc hachures.cc
          line_ends.cc mask_compare.cc skeleton.cc stroke_io.cc strokes.cc visibility.cc
  PUBLIC penrelief::mesh
  PRIVATE Threads::Threads)
