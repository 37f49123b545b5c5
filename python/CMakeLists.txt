# The Python package gearpi (python/gearpi/ over the C extension python/src/, linked to
# libgearpi.so): built when the Python of Python3_EXECUTABLE (default /usr/bin/python3,
# Debian's) has its headers (python3-dev) and numpy (python3-numpy); else skipped with a
# message, and the C library and program build as before. In the build tree the package is
# BUILD/python/gearpi (PYTHONPATH=BUILD/python); cmake --install puts it into the Python
# site directory under the prefix (GP_PYTHON_INSTALL_DIR). Tests: tests/python/test_*.py.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python of the gearpi package")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
if(NOT Python3_Development.Module_FOUND OR NOT Python3_NumPy_FOUND)
  message(STATUS "gearpi: the Python package is skipped: ${Python3_EXECUTABLE} needs its "
    "headers and numpy (python3-dev, python3-numpy: scripts/deps.sh)")
  return()
endif()
message(STATUS "gearpi: the Python package for ${Python3_EXECUTABLE} "
  "(Python ${Python3_VERSION}, numpy ${Python3_NumPy_VERSION})")

set(GP_PY_DIR ${CMAKE_BINARY_DIR}/python/gearpi)
file(GLOB GP_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c)
file(GLOB GP_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gearpi/*.py)
Python3_add_library(gearpi_python MODULE WITH_SOABI ${GP_PY_SOURCES})
target_link_libraries(gearpi_python PRIVATE gearpi_shared Python3::NumPy)
target_include_directories(gearpi_python PRIVATE ${CMAKE_SOURCE_DIR}/include)
set_target_properties(gearpi_python PROPERTIES OUTPUT_NAME _gearpi
  LIBRARY_OUTPUT_DIRECTORY ${GP_PY_DIR} C_VISIBILITY_PRESET hidden)

# the pure-Python files beside the extension, copied when they change
set(GP_PY_COPIES)
foreach(f ${GP_PY_FILES})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${GP_PY_DIR}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${f}
    ${GP_PY_DIR}/${name} DEPENDS ${f})
  list(APPEND GP_PY_COPIES ${GP_PY_DIR}/${name})
endforeach()
add_custom_target(gearpi_python_files ALL DEPENDS ${GP_PY_COPIES})
add_dependencies(gearpi_python gearpi_python_files)

# install: <prefix>/lib/pythonX.Y/dist-packages (Debian) or site-packages
if(NOT GP_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c
    "import sys; d = 'dist-packages' if any(p.endswith('dist-packages') for p in sys.path) else 'site-packages'; print('lib/python%d.%d/%s' % (sys.version_info[0], sys.version_info[1], d))"
    OUTPUT_VARIABLE GP_PY_SITE OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(GP_PYTHON_INSTALL_DIR ${GP_PY_SITE} CACHE STRING
    "Where cmake --install puts the gearpi package, relative to the prefix")
endif()
if(NOT GP_SANITIZE AND NOT GP_FUZZ)
  include(GNUInstallDirs)
  file(RELATIVE_PATH GP_PY_TO_LIB /${GP_PYTHON_INSTALL_DIR}/gearpi /${CMAKE_INSTALL_LIBDIR})
  set_target_properties(gearpi_python PROPERTIES INSTALL_RPATH "$ORIGIN/${GP_PY_TO_LIB}")
  install(TARGETS gearpi_python LIBRARY DESTINATION ${GP_PYTHON_INSTALL_DIR}/gearpi)
  install(FILES ${GP_PY_FILES} DESTINATION ${GP_PYTHON_INSTALL_DIR}/gearpi)
endif()

# tests/python/test_*.py: one ctest test each (unittest), quick unless listed slow
file(GLOB GP_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/python/test_*.py)
foreach(script ${GP_PY_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME py_${name} COMMAND ${Python3_EXECUTABLE} -m unittest -v ${name}
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/python)
  set_tests_properties(py_${name} PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GEARPI=$<TARGET_FILE:gearpi>;GP_SOURCE_DIR=${CMAKE_SOURCE_DIR};OMP_WAIT_POLICY=passive;PYTHONDONTWRITEBYTECODE=1")
  gp_test_labels(py_${name})
endforeach()
