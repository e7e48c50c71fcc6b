# Finds what the Python package (python/) needs: the interpreter with its development headers,
# numpy and pybind11. Sets CDPR_PYTHON_ENABLED, and CDPR_PYTHON_EMBED when the embedding library
# is there too (bench/bench_python.cpp). Anything missing turns the package off with a message,
# never an error, so a machine without Python builds the rest as before.
set(CDPR_PYTHON_ENABLED OFF)
set(CDPR_PYTHON_EMBED OFF)
if(CDPR_SANITIZE OR CDPR_FUZZ)
  # The interpreter is not built with the sanitizers: the module could load only with the
  # runtime preloaded, so these builds leave it out.
  message(STATUS "cdpr: Python package off (CDPR_SANITIZE / CDPR_FUZZ build)")
  return()
endif()
# The system interpreter (Debian's python3-numpy, python3-pytest), not whichever python3 comes
# first on PATH (a pyenv one without numpy), unless the user names one.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the cdpr package")
endif()
find_package(Python3 3.7 QUIET COMPONENTS Interpreter Development.Module OPTIONAL_COMPONENTS
             Development.Embed)
if(NOT Python3_Interpreter_FOUND OR NOT Python3_Development.Module_FOUND)
  message(STATUS "cdpr: Python package off: no Python 3 interpreter with development headers "
                 "(python3-dev)")
  return()
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "cdpr: Python package off: pybind11 not found (pybind11-dev)")
  return()
endif()
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy" RESULT_VARIABLE cdpr_numpy_rc
                OUTPUT_QUIET ERROR_QUIET)
if(NOT cdpr_numpy_rc EQUAL 0)
  message(STATUS "cdpr: Python package off: ${Python3_EXECUTABLE} cannot import numpy "
                 "(python3-numpy)")
  return()
endif()
set(CDPR_PYTHON_ENABLED ON)
if(Python3_Development.Embed_FOUND)
  set(CDPR_PYTHON_EMBED ON)
endif()
message(STATUS "cdpr: Python package on (${Python3_EXECUTABLE}, pybind11 ${pybind11_VERSION})")
# The module is a shared object that links the static libraries, so these must be
# position-independent. GCC's -fPIC also assumes that every exported function may be interposed
# at load time and stops inlining them; -fno-semantic-interposition restores the inlining (the
# module exports nothing but its init function anyway), so the library is as fast as without.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-fno-semantic-interposition)
endif()
