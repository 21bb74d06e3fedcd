# The `contactplan` Python package (docs/python.md): the pybind11 extension `_contactplan` and the
# pure-Python files, laid out as ${CMAKE_CURRENT_BINARY_DIR}/contactplan so that
# PYTHONPATH=<build>/python makes `import contactplan` work from the build tree.

if(CONTACTPLAN_SANITIZE OR CONTACTPLAN_FUZZ)
  # An instrumented extension cannot be loaded by an uninstrumented interpreter.
  message(STATUS "Python package not built: CONTACTPLAN_SANITIZE / CONTACTPLAN_FUZZ is on")
  return()
endif()

# Debian's interpreter is the one Debian's pybind11-dev and python3-numpy serve; a `python3` found
# first on PATH (pyenv, venv) usually lacks numpy. Pass -DPython_EXECUTABLE=... to choose another.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Interpreter the Python package is built for")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 REQUIRED CONFIG)

execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy" RESULT_VARIABLE numpy_missing
                OUTPUT_QUIET ERROR_QUIET)
if(numpy_missing)
  message(FATAL_ERROR "${Python_EXECUTABLE} cannot import numpy (Debian: python3-numpy); "
                      "set Python_EXECUTABLE to an interpreter that can")
endif()

set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/contactplan)

# NO_EXTRAS: no link-time optimization (the static libraries are not LTO objects), no strip.
pybind11_add_module(_contactplan NO_EXTRAS src/module.cc src/bind_model.cc src/bind_sim.cc
                    src/bind_plan.cc src/convert.cc)
target_link_libraries(_contactplan PRIVATE contactplan_sim contactplan_plan_local)
target_compile_definitions(_contactplan PRIVATE CONTACTPLAN_VERSION="${PROJECT_VERSION}")
set_target_properties(_contactplan PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})

# Pure-Python files, copied beside the extension whenever they change.
set(python_files __init__.py _contactplan.pyi py.typed)
set(copied_files)
foreach(file ${python_files})
  add_custom_command(OUTPUT ${package_dir}/${file}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different
                             ${CMAKE_CURRENT_SOURCE_DIR}/contactplan/${file} ${package_dir}/${file}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/contactplan/${file}
                     COMMENT "Copying python/contactplan/${file}")
  list(APPEND copied_files ${package_dir}/${file})
endforeach()
add_custom_target(contactplan_python ALL DEPENDS ${copied_files})
add_dependencies(_contactplan contactplan_python)

# `cmake --install <build>` puts the package in the interpreter's site directory under the install
# prefix (Debian, prefix /usr/local: /usr/local/lib/python3.11/dist-packages).
execute_process(
  COMMAND ${Python_EXECUTABLE} -c
          "import sys; print(f'lib/python{sys.version_info[0]}.{sys.version_info[1]}/' + ('dist-packages' if 'dist-packages' in ''.join(sys.path) else 'site-packages'))"
  OUTPUT_VARIABLE default_install_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
set(CONTACTPLAN_PYTHON_INSTALL_DIR ${default_install_dir}
    CACHE STRING "Install directory of the contactplan package, relative to CMAKE_INSTALL_PREFIX")
install(TARGETS _contactplan LIBRARY DESTINATION ${CONTACTPLAN_PYTHON_INSTALL_DIR}/contactplan)
install(FILES ${copied_files} DESTINATION ${CONTACTPLAN_PYTHON_INSTALL_DIR}/contactplan)

if(CONTACTPLAN_BUILD_TESTS)
  set(python_test_env
      "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}" "PYTHONDONTWRITEBYTECODE=1"
      "CONTACTPLAN_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "CONTACTPLAN_CLI=$<TARGET_FILE:contactplan>")
  # Standard-library unittest: no test runner beyond the interpreter is needed.
  foreach(test_name test_model test_step test_rollout test_plan)
    add_test(NAME python_${test_name}
             COMMAND ${Python_EXECUTABLE} -m unittest -v ${test_name}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python_${test_name} PROPERTIES ENVIRONMENT "${python_test_env}")
  endforeach()
  # Its GIL test times a second thread against a rollout: keep other tests off the cores.
  set_tests_properties(python_test_rollout PROPERTIES RUN_SERIAL ON)
  add_test(NAME python_example_planar_hand_step
           COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/planar_hand_step.py)
  set_tests_properties(python_example_planar_hand_step PROPERTIES ENVIRONMENT "${python_test_env}")
endif()
