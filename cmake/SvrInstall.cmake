# Install rules and the Debian package (issue 8): service binaries, the svr CLI, default
# configuration, worlds, scenarios, Fast DDS profiles, systemd units, sysctl and sysusers
# drop-ins, in FHS places (docs/deployment.md lists them):
#
#   cmake --install build --prefix /usr            # /usr/bin, /etc/svr, /usr/lib/systemd/system
#   DESTDIR=/tmp/root cmake --install build --prefix /usr   # into a scratch root
#   cpack --config build/CPackConfig.cmake -B out/package   # svr_<version>_<arch>.deb
#
# This file has two halves. At configure time (included from the top-level CMakeLists.txt)
# it declares the plain install rules and CPack. The files whose text names install paths
# (units, env files, configs with paths) cannot be written then: `--prefix` is only known at
# install time. So the second half runs at install time (SVR_INSTALL_STAGE), configures them
# for the actual prefix and installs them with file(INSTALL), which honours DESTDIR.

if(SVR_INSTALL_STAGE)
  # ---- install time ----------------------------------------------------------------------
  set(prefix "${CMAKE_INSTALL_PREFIX}")
  # GNUInstallDirs' rule: /usr keeps its configuration in /etc, other prefixes in <prefix>/etc.
  if(prefix STREQUAL "/usr")
    set(SVR_SYSCONFDIR "/etc")
  else()
    set(SVR_SYSCONFDIR "${prefix}/etc")
  endif()
  set(SVR_BINDIR "${prefix}/bin")
  set(SVR_DATADIR "${prefix}/share/svr")
  set(SVR_DOCDIR "${prefix}/share/doc/svr")
  set(staging "${SVR_INSTALL_BINARY_DIR}/install-staging")
  file(REMOVE_RECURSE "${staging}")

  # Configures @VAR@ placeholders of `source` into the staging folder as `name` and installs
  # it into `destination` with `permissions`.
  function(svr_install_configured source name destination)
    configure_file("${source}" "${staging}/${name}" @ONLY)
    file(INSTALL "${staging}/${name}" DESTINATION "${destination}"
         PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
  endfunction()

  set(robot_units "")
  set(workstation_units "")
  foreach(service ${SVR_INSTALL_SERVICES})
    string(REPLACE "_" "-" unit "svr-${service}")
    if(service STREQUAL "sensor_gateway" OR service STREQUAL "policy")
      list(APPEND robot_units "${unit}.service")
    else()
      list(APPEND workstation_units "${unit}.service")
    endif()
    svr_install_configured("${SVR_INSTALL_SOURCE_DIR}/deploy/systemd/${unit}.service.in" "${unit}.service"
                           "${prefix}/lib/systemd/system")
    svr_install_configured("${SVR_INSTALL_SOURCE_DIR}/deploy/env/${service}.env" "${service}.env"
                           "${SVR_SYSCONFDIR}/svr")
    # The shipped configs name scenarios relative to deploy/config/; installed, they name the
    # installed scenarios. A recorder started by hand writes below the state directory.
    set(config "${SVR_INSTALL_SOURCE_DIR}/deploy/config/${service}.yaml")
    if(EXISTS "${config}")
      file(READ "${config}" text)
      string(REPLACE "../scenarios/" "${SVR_DATADIR}/scenarios/" text "${text}")
      string(REPLACE "out/bags/run" "/var/lib/svr/bags/run" text "${text}")
      file(WRITE "${staging}/${service}.yaml" "${text}")
      file(INSTALL "${staging}/${service}.yaml" DESTINATION "${SVR_SYSCONFDIR}/svr")
    else()
      message(WARNING "svr install: ${service} has no deploy/config/${service}.yaml; its unit expects one")
    endif()
  endforeach()
  # Wants= with no unit would be an error; the robot and workstation halves are always built
  # with at least one service each in practice, the placeholder keeps the file valid if not.
  if(NOT robot_units)
    set(robot_units "network-online.target")
  endif()
  if(NOT workstation_units)
    set(workstation_units "network-online.target")
  endif()
  string(REPLACE ";" " " SVR_ROBOT_UNITS "${robot_units}")
  string(REPLACE ";" " " SVR_WORKSTATION_UNITS "${workstation_units}")
  foreach(target svr-robot.target svr-workstation.target svr-discovery-server.service)
    svr_install_configured("${SVR_INSTALL_SOURCE_DIR}/deploy/systemd/${target}.in" "${target}"
                           "${prefix}/lib/systemd/system")
  endforeach()
  # Fast DDS profiles are edited per site (the discovery server's address): configuration.
  file(GLOB profiles "${SVR_INSTALL_SOURCE_DIR}/deploy/fastdds/*.xml")
  file(INSTALL ${profiles} DESTINATION "${SVR_SYSCONFDIR}/svr/fastdds")
  foreach(env svr.env discovery_server.env)
    svr_install_configured("${SVR_INSTALL_SOURCE_DIR}/deploy/env/${env}" "${env}" "${SVR_SYSCONFDIR}/svr")
  endforeach()
  return()
endif()

# ---- configure time ----------------------------------------------------------------------
include(GNUInstallDirs)

# Services whose executables this build has; colocation and synthesis join once their
# targets exist. The svr CLI is installed with them.
set(SVR_INSTALL_SERVICES "")
foreach(service sensor_gateway colocation virtual_world synthesis policy recorder)
  if(TARGET svr_${service})
    list(APPEND SVR_INSTALL_SERVICES ${service})
    install(TARGETS svr_${service} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
install(TARGETS svr RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Data: worlds and scenarios (scenarios name their worlds as ../worlds/, kept side by side).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/worlds ${PROJECT_SOURCE_DIR}/deploy/scenarios
        DESTINATION ${CMAKE_INSTALL_DATADIR}/svr FILES_MATCHING PATTERN "*.yaml")
# Kernel settings for large UDP samples, and the svr system user; both read from
# <prefix>/lib (systemd-sysctl and systemd-sysusers also search /usr/local/lib).
install(FILES ${PROJECT_SOURCE_DIR}/deploy/sysctl/60-svr-fastdds.conf DESTINATION lib/sysctl.d)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/systemd/svr.sysusers.conf DESTINATION lib/sysusers.d RENAME svr.conf)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} FILES_MATCHING PATTERN "*.md")

# Units, env files and configs: written at install time for the actual prefix (see the top).
install(CODE "
  set(SVR_INSTALL_STAGE ON)
  set(SVR_INSTALL_SOURCE_DIR \"${PROJECT_SOURCE_DIR}\")
  set(SVR_INSTALL_BINARY_DIR \"${PROJECT_BINARY_DIR}\")
  set(SVR_INSTALL_SERVICES \"${SVR_INSTALL_SERVICES}\")
  include(\"${CMAKE_CURRENT_LIST_FILE}\")
")

# ---- the Debian package --------------------------------------------------------------------
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME svr)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "SVR: a real car-like robot driving among virtual obstacles (services, CLI, systemd units)")
set(CPACK_PACKAGE_CONTACT "SVR maintainers <svr@localhost>")
# Install with DESTDIR into the staging root and prefix /usr, so the install-time half above
# sees the prefix the package has (/usr, configuration in /etc).
set(CPACK_SET_DESTDIR ON)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
# Library dependencies from the binaries (dpkg-shlibdeps), plus the discovery server's tool.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "fastdds-tools")

# Everything under /etc is a conffile: dpkg keeps local edits on upgrade.
set(svr_conffiles "")
foreach(service ${SVR_INSTALL_SERVICES})
  string(APPEND svr_conffiles "/etc/svr/${service}.env\n")
  if(EXISTS ${PROJECT_SOURCE_DIR}/deploy/config/${service}.yaml)
    string(APPEND svr_conffiles "/etc/svr/${service}.yaml\n")
  endif()
endforeach()
string(APPEND svr_conffiles "/etc/svr/svr.env\n/etc/svr/discovery_server.env\n")
file(GLOB svr_profiles RELATIVE ${PROJECT_SOURCE_DIR}/deploy/fastdds ${PROJECT_SOURCE_DIR}/deploy/fastdds/*.xml)
foreach(profile ${svr_profiles})
  string(APPEND svr_conffiles "/etc/svr/fastdds/${profile}\n")
endforeach()
set(svr_control ${PROJECT_BINARY_DIR}/packaging)
file(WRITE ${svr_control}/conffiles "${svr_conffiles}")
foreach(script postinst prerm postrm)
  configure_file(${PROJECT_SOURCE_DIR}/deploy/packaging/${script} ${svr_control}/${script} COPYONLY)
endforeach()
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${svr_control}/conffiles ${svr_control}/postinst ${svr_control}/prerm ${svr_control}/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
