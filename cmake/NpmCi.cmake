# cmake -DDIR=<folder with package.json> -P NpmCi.cmake: `npm ci` there unless
# node_modules already holds the locked playwright-core, so that rebuilds
# (and offline machines that installed once) do not touch the network. A
# missing npm or a failed install only warns: the browser test then fails
# with the reason.
file(READ ${DIR}/package.json manifest)
string(JSON wanted GET ${manifest} dependencies playwright-core)
set(installed_manifest ${DIR}/node_modules/playwright-core/package.json)
if(EXISTS ${installed_manifest})
  file(READ ${installed_manifest} installed)
  string(JSON version GET ${installed} version)
  if(version STREQUAL wanted)
    return()
  endif()
endif()
find_program(NPM npm)
if(NOT NPM)
  message(WARNING "npm not found: cannot install playwright-core ${wanted} for the browser test "
                  "(scripts/setup.sh installs nodejs and npm)")
  return()
endif()
message(STATUS "npm ci --prefix ${DIR} (playwright-core ${wanted})")
execute_process(COMMAND ${NPM} ci --prefix ${DIR} --no-audit --no-fund RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(WARNING "npm ci --prefix ${DIR} failed (${rc}): the browser test will fail")
endif()
