# install.cmake - what `cmake --install build --prefix P` puts under P (included from core/):
#   include/ppj/    ppj.hpp (the library), sample.hpp + glsl.hpp (header-only, per sample),
#                   frame.hpp (frames: the map header-only, generate_frame_into in the library),
#                   pj1.glsl owen.glsl pmj02.glsl padding.glsl sobol.glsl frame.glsl float.glsl (for shaders and C++)
#   lib/libppj.a    the library: backends cpu-reference, cpu, and vulkan when PPJ_VULKAN (the loader
#                   opened at run time)
#   lib/cmake/ppj/  ppjConfig.cmake, ppjConfigVersion.cmake, ppjTargets*.cmake (ppj::ppj)
#   lib/pkgconfig/ppj.pc
# A wheel (SKBUILD) carries only the shader definitions, as ppj/include/ppj/*.glsl, where
# ppj.shader_include_dir() finds them.
include(CMakePackageConfigHelpers)

if(SKBUILD)
  install(FILES ${PPJ_SHADER_INCLUDES} DESTINATION ppj/include/ppj)
else()
  set(_ppj_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/ppj)
  install(TARGETS ppj_core EXPORT ppjTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES ${PROJECT_SOURCE_DIR}/core/include/ppj/ppj.hpp ${PROJECT_SOURCE_DIR}/core/include/ppj/glsl.hpp
                ${PROJECT_SOURCE_DIR}/core/include/ppj/sample.hpp ${PROJECT_SOURCE_DIR}/core/include/ppj/frame.hpp
                ${PPJ_SHADER_INCLUDES}
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ppj)
  install(EXPORT ppjTargets NAMESPACE ppj:: DESTINATION ${_ppj_cmake_dir})

  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ppjConfig.cmake.in
                                ${PROJECT_BINARY_DIR}/ppjConfig.cmake
                                INSTALL_DESTINATION ${_ppj_cmake_dir}
                                PATH_VARS CMAKE_INSTALL_INCLUDEDIR)
  # 0.x: a minor version may change the interface.
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/ppjConfigVersion.cmake
                                   VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/ppjConfig.cmake ${PROJECT_BINARY_DIR}/ppjConfigVersion.cmake
          DESTINATION ${_ppj_cmake_dir})

  # pkg-config: relocatable (the prefix is the .pc file's own place), so `--prefix P` at install
  # time works. The library is static, so its dependencies are in Requires/Libs, not .private.
  # The Vulkan backend opens the loader at run time (dlopen): no vulkan in Requires, -ldl in Libs.
  file(RELATIVE_PATH PPJ_PC_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
  string(REGEX REPLACE "/$" "" PPJ_PC_PREFIX "${PPJ_PC_PREFIX}")
  set(PPJ_PC_REQUIRES "glm")
  set(PPJ_PC_LIBS "")
  if(PPJ_VULKAN AND CMAKE_DL_LIBS)
    set(PPJ_PC_LIBS " -l${CMAKE_DL_LIBS}")
  endif()
  configure_file(${PROJECT_SOURCE_DIR}/cmake/ppj.pc.in ${PROJECT_BINARY_DIR}/ppj.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/ppj.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endif()
