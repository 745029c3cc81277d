# Plotly (MIT licence), the charting library inlined into report.html: a pinned copy in
# third_party/ (see its README), checked against its SHA-256 so that an accidental edit is
# caught; the build needs no network. Sets IDENTUNE_PLOTLY_JS to the file's path.
set(IDENTUNE_PLOTLY_JS ${PROJECT_SOURCE_DIR}/third_party/plotly.js-dist-min/plotly.min.js)
set(_plotly_sha256 6d21266ce1bd7d9e5ab4e115989c70c20de0382fd973a8f26ab58619eba4d603)
file(SHA256 ${IDENTUNE_PLOTLY_JS} _plotly_actual)
if(NOT _plotly_actual STREQUAL _plotly_sha256)
  message(FATAL_ERROR "identune: ${IDENTUNE_PLOTLY_JS} has SHA-256 ${_plotly_actual}, expected "
                      "${_plotly_sha256} (plotly.js-dist-min 2.35.2)")
endif()
