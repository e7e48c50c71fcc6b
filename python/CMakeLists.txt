# The Python package cdpr: the compiled extension cdpr._cdpr (pybind11) and the pure-Python layer
# of python/cdpr/. The build tree's build/python/ is an importable copy (PYTHONPATH=build/python);
# `cmake --install` puts the package in <prefix>/${CDPR_PYTHON_INSTALL_DIR}.
file(GLOB CDPR_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no LTO or stripping of the module, so it is built with the same flags as the
# libraries it links (the benchmark compares it with the C++ run).
pybind11_add_module(_cdpr MODULE NO_EXTRAS ${CDPR_PY_SOURCES})
target_link_libraries(_cdpr PRIVATE cdpr_studies)
target_compile_options(_cdpr PRIVATE ${CDPR_WARNINGS})
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 false positives: Eigen default arguments of the bindings (py::arg("p") = Vec3::Zero())
  # copied inside pybind11's argument loader look uninitialised to it.
  target_compile_options(_cdpr PRIVATE -Wno-maybe-uninitialized)
endif()
set(CDPR_PY_BUILD_DIR ${CMAKE_CURRENT_BINARY_DIR}/cdpr)
set_target_properties(_cdpr PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CDPR_PY_BUILD_DIR})
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  # Only PyInit__cdpr is exported: the static libraries' symbols stay private to the module, so
  # a program that embeds Python and links the libraries too (bench_python) keeps two separate
  # copies instead of mixing them.
  target_link_options(_cdpr PRIVATE -Wl,--exclude-libs,ALL)
endif()

# The pure-Python files, copied into the build tree's package (re-copied when they change).
file(GLOB CDPR_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cdpr/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/cdpr/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/cdpr/py.typed)
foreach(f ${CDPR_PY_FILES})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${CDPR_PY_BUILD_DIR}/${name} COPYONLY)
endforeach()

# Debian's interpreter searches <prefix>/lib/python3/dist-packages for prefix /usr; for another
# prefix set PYTHONPATH=<prefix>/lib/python3/dist-packages.
set(CDPR_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where `cmake --install` puts the Python package cdpr, relative to the prefix")
install(TARGETS _cdpr LIBRARY DESTINATION ${CDPR_PYTHON_INSTALL_DIR}/cdpr)
install(FILES ${CDPR_PY_FILES} DESTINATION ${CDPR_PYTHON_INSTALL_DIR}/cdpr)

if(CDPR_BUILD_TESTS)
  # tests/python/ with pytest, against the build tree's package and the CLI.
  add_test(NAME python COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                               ${CMAKE_SOURCE_DIR}/tests/python)
  set_tests_properties(python PROPERTIES TIMEOUT 300 ENVIRONMENT
    "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};CDPR_CLI=$<TARGET_FILE:cdpr>;CDPR_SOURCE_DIR=${CMAKE_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
endif()
