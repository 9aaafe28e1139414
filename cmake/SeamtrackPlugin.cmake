# seamtrack_add_plugin(<name> SOURCES <files...>)
#
# Builds a seamtrack plugin: a MODULE library named <name>.so (the plugin's name, the folder's name
# and the target's name are the same), with hidden visibility (and the symbols of static libraries
# excluded) so that the descriptor is its only export, linked against the SDK. In the seamtrack tree it lands in the build tree's plugin
# directory and installs to <libdir>/seamtrack/plugins; a vendor build gets a plain module.
function(seamtrack_add_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  add_library(${name} MODULE ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES
    PREFIX ""
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  target_compile_features(${name} PRIVATE cxx_std_20)
  target_link_libraries(${name} PRIVATE seamtrack::sdk)
  # Symbols from static libraries linked in stay inside too, whatever their visibility (GCC gives
  # the resolvers of target_clones functions default visibility, for one).
  if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
    target_link_options(${name} PRIVATE "LINKER:--exclude-libs,ALL")
  endif()
  if(DEFINED SEAMTRACK_PLUGIN_OUTPUT_DIR)  # building inside the seamtrack tree
    set_target_properties(${name} PROPERTIES
      LIBRARY_OUTPUT_DIRECTORY ${SEAMTRACK_PLUGIN_OUTPUT_DIR}
      INSTALL_RPATH "$ORIGIN/../..")
    install(TARGETS ${name} LIBRARY DESTINATION ${SEAMTRACK_PLUGIN_INSTALL_DIR})
    set_property(GLOBAL APPEND PROPERTY SEAMTRACK_PLUGINS ${name})
  endif()
endfunction()
