# Installing penrelief as a tool: a moved install prefix, the .deb, the man
# pages against --help, bash completion, and the commit --version names.
add_test(NAME install_relocated
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME deb_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deb_test.sh ${PROJECT_BINARY_DIR})
add_test(NAME man_pages COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/man_test.py
  $<TARGET_FILE:penrelief> ${PROJECT_BINARY_DIR}/man)
add_test(NAME bash_completion COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/completion_test.sh
  ${PROJECT_BINARY_DIR}/completion/penrelief $<TARGET_FILE:penrelief>)
add_test(NAME git_commit COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/git_commit_test.sh
  ${PROJECT_SOURCE_DIR})
# Both install from the build tree (its install_manifest.txt): one at a time.
set_tests_properties(install_relocated deb_package PROPERTIES RESOURCE_LOCK penrelief_install)
