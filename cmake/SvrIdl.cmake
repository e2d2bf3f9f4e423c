# Build-time code generation for the IDL types under idl/ with Debian's fastddsgen.
#
#   svr_add_idl(<target> <package>/msg/<Name>.idl)
#
# generates <Name>.h/.cxx, <Name>PubSubTypes.h/.cxx and <Name>TypeObject.h/.cxx into
# ${SVR_IDL_GEN_DIR}/<package>/msg/ (the build tree) and adds them to <target>.
# fastddsgen also emits every included type next to the main one; those copies are
# discarded, so each type is generated and compiled exactly once, by its own line.
#
#   svr_finalize_idl(<target>)
#
# writes the type registry (ROS 2 name -> type support factory) of every type added.

find_program(SVR_FASTDDSGEN fastddsgen REQUIRED)

set(SVR_IDL_ROOT ${CMAKE_SOURCE_DIR}/idl)
set(SVR_IDL_GEN_DIR ${CMAKE_BINARY_DIR}/idl_gen)

# Collects the IDL files <idl> includes, transitively, so a change to Header.idl
# regenerates everything that embeds a Header.
function(_svr_idl_dependencies idl out_var)
  set(pending ${idl})
  set(seen "")
  while(pending)
    list(POP_FRONT pending current)
    file(STRINGS ${SVR_IDL_ROOT}/${current} include_lines REGEX "^#include \"[^\"]+\"")
    foreach(line IN LISTS include_lines)
      string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" included "${line}")
      if(NOT included IN_LIST seen)
        list(APPEND seen ${included})
        list(APPEND pending ${included})
      endif()
    endforeach()
  endwhile()
  list(TRANSFORM seen PREPEND ${SVR_IDL_ROOT}/)
  set(${out_var} ${seen} PARENT_SCOPE)
endfunction()

function(svr_add_idl target idl)
  if(NOT idl MATCHES "^([a-z0-9_]+)/msg/([A-Za-z0-9]+)\\.idl$")
    message(FATAL_ERROR "svr_add_idl: '${idl}' is not of the form <package>/msg/<Name>.idl")
  endif()
  set(package ${CMAKE_MATCH_1})
  set(name ${CMAKE_MATCH_2})
  # fastddsgen 2.3 declares register<Name>Types() in the global namespace and keys type
  # objects by the bare <Name>, so two packages must not define types of the same name.
  get_property(taken GLOBAL PROPERTY SVR_IDL_BARE_NAMES)
  if(name IN_LIST taken)
    message(FATAL_ERROR "svr_add_idl: a type named '${name}' already exists in another package; "
                        "fastddsgen 2.3 cannot generate two types with the same bare name")
  endif()
  set_property(GLOBAL APPEND PROPERTY SVR_IDL_BARE_NAMES ${name})
  set(out_dir ${SVR_IDL_GEN_DIR}/${package}/msg)
  set(scratch_dir ${CMAKE_BINARY_DIR}/idl_scratch/${package}/${name})
  set(outputs "")
  foreach(suffix .h .cxx PubSubTypes.h PubSubTypes.cxx TypeObject.h TypeObject.cxx)
    list(APPEND outputs ${out_dir}/${name}${suffix})
  endforeach()
  _svr_idl_dependencies(${idl} deps)
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${scratch_dir}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${scratch_dir} ${out_dir}
    COMMAND ${SVR_FASTDDSGEN} -typeros2 -typeobject -cs -replace
            -I ${SVR_IDL_ROOT} -t ${scratch_dir} -d ${scratch_dir} ${SVR_IDL_ROOT}/${idl} > ${scratch_dir}/fastddsgen.log
    COMMAND ${CMAKE_COMMAND} -E copy
            ${scratch_dir}/${name}.h ${scratch_dir}/${name}.cxx
            ${scratch_dir}/${name}PubSubTypes.h ${scratch_dir}/${name}PubSubTypes.cxx
            ${scratch_dir}/${name}TypeObject.h ${scratch_dir}/${name}TypeObject.cxx
            ${out_dir}/
    DEPENDS ${SVR_IDL_ROOT}/${idl} ${deps}
    COMMENT "fastddsgen ${idl}"
    VERBATIM)
  target_sources(${target} PRIVATE ${outputs})
  # Type-object code runs once at start-up and is the largest generated unit: build it
  # unoptimised to save compile time on small machines; serialization keeps -O3.
  set_source_files_properties(${out_dir}/${name}TypeObject.cxx PROPERTIES COMPILE_OPTIONS -O0)
  set_property(TARGET ${target} APPEND PROPERTY SVR_IDL_TYPES "${package}/msg/${name}")
endfunction()

function(svr_finalize_idl target)
  get_property(types TARGET ${target} PROPERTY SVR_IDL_TYPES)
  set(includes "")
  set(entries "")
  foreach(type IN LISTS types)
    string(REGEX REPLACE "^([a-z0-9_]+)/msg/([A-Za-z0-9]+)$" "\\1" package ${type})
    string(REGEX REPLACE "^([a-z0-9_]+)/msg/([A-Za-z0-9]+)$" "\\2" name ${type})
    string(APPEND includes "#include \"${type}PubSubTypes.h\"\n#include \"${type}TypeObject.h\"\n")
    string(APPEND entries
      "    {\"${type}\", \"${package}::msg::dds_::${name}_\", \"${package}::msg::${name}\",\n"
      "     &typeid(${package}::msg::${name}),\n"
      "     [] { return TypeSupportPtr(new ${package}::msg::${name}PubSubType()); },\n"
      "     [] { ::register${name}Types(); }},\n")
  endforeach()
  set(SVR_IDL_INCLUDES "${includes}")
  set(SVR_IDL_ENTRIES "${entries}")
  configure_file(${SVR_IDL_ROOT}/generated_type_table.cpp.in ${SVR_IDL_GEN_DIR}/generated_type_table.cpp @ONLY)
  target_sources(${target} PRIVATE ${SVR_IDL_GEN_DIR}/generated_type_table.cpp)
endfunction()
