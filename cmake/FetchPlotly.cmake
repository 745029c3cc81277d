# Plotly (MIT licence), the charting library inlined into report.html, from the npm
# registry at configure time: the pinned tarball, checked against its SHA-256, extracted
# once into the build tree. Sets IDENTUNE_PLOTLY_JS to the path of plotly.min.js.
set(IDENTUNE_PLOTLY_VERSION 2.35.2)
set(IDENTUNE_PLOTLY_SHA256 519b4874ce25867da4e8f59e6356a8ac0d36990f0901a54c2189d75e793dcb8b)
set(_plotly_dir ${CMAKE_BINARY_DIR}/_deps/plotly-${IDENTUNE_PLOTLY_VERSION})
set(IDENTUNE_PLOTLY_JS ${_plotly_dir}/package/plotly.min.js)
if(NOT EXISTS ${IDENTUNE_PLOTLY_JS})
  set(_tarball ${_plotly_dir}.tgz)
  file(DOWNLOAD
    https://registry.npmjs.org/plotly.js-dist-min/-/plotly.js-dist-min-${IDENTUNE_PLOTLY_VERSION}.tgz
    ${_tarball}
    EXPECTED_HASH SHA256=${IDENTUNE_PLOTLY_SHA256}
    STATUS _status)
  list(GET _status 0 _code)
  if(NOT _code EQUAL 0)
    list(GET _status 1 _message)
    message(FATAL_ERROR "identune: could not download plotly.js-dist-min ${IDENTUNE_PLOTLY_VERSION} "
                        "from the npm registry (${_message}); the report needs it")
  endif()
  file(ARCHIVE_EXTRACT INPUT ${_tarball} DESTINATION ${_plotly_dir})
  file(REMOVE ${_tarball})
endif()
