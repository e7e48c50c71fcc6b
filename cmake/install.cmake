# Install rules and the relocatable package config: `find_package(cdpr)` then gives cdpr::core
# (the library, core/include/cdpr/**) and cdpr::studies (the study runner,
# studies/include/cdpr/studies/study.hpp). Every path in the exported targets is relative to the
# install prefix, so the installed tree can be moved.
include(CMakePackageConfigHelpers)
set(CDPR_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/cdpr)

# The include trees as they are in the source: core/include/cdpr/** and studies/include/cdpr/**.
install(DIRECTORY ${CMAKE_SOURCE_DIR}/core/include/cdpr ${CMAKE_SOURCE_DIR}/studies/include/cdpr
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(TARGETS cdpr_core cdpr_studies EXPORT cdprTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS cdpr RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT cdprTargets NAMESPACE cdpr:: DESTINATION ${CDPR_CMAKE_DIR})

# cdprConfig.cmake finds the libraries' public dependencies; MPI only if the study runner was
# built with it (CDPR_MPI_ENABLED, studies/CMakeLists.txt).
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/cdprConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/cmake/cdprConfig.cmake
                              INSTALL_DESTINATION ${CDPR_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/cdprConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cmake/cdprConfig.cmake
              ${CMAKE_BINARY_DIR}/cmake/cdprConfigVersion.cmake
        DESTINATION ${CDPR_CMAKE_DIR})
