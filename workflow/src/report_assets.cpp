// The charting library of report.html, linked into the executable byte for byte (the
// assembler's .incbin; IDENTUNE_PLOTLY_JS is set by cmake/FetchPlotly.cmake), so that the
// report is self-contained wherever identune runs.
#include "identune/workflow/report_assets.h"

#define IDENTUNE_STRINGIFY2(x) #x
#define IDENTUNE_STRINGIFY(x) IDENTUNE_STRINGIFY2(x)

__asm__(".section .rodata\n"
        ".global identune_plotly_begin\n"
        "identune_plotly_begin:\n"
        ".incbin \"" IDENTUNE_STRINGIFY(IDENTUNE_PLOTLY_JS) "\"\n"
        ".global identune_plotly_end\n"
        "identune_plotly_end:\n"
        ".byte 0\n"
        ".previous\n");

extern "C" const char identune_plotly_begin[];
extern "C" const char identune_plotly_end[];

namespace identune::workflow {

std::string_view PlotlyJs() {
  return {identune_plotly_begin,
          static_cast<std::size_t>(identune_plotly_end - identune_plotly_begin)};
}

}  // namespace identune::workflow
