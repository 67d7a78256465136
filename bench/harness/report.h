// `semloc report INPUT -o report.html`: one self-contained HTML page (images inline, no
// network) of a run directory (metrics.json), a sweep directory (sweep.json) or a table
// a command wrote (reloc eval / replay / channels, ablate: -o FILE.md). Every table
// sorts by a click on its header. Opened as report.html#selftest the page checks itself
// (images decoded, tables sorted, script errors, load time) into <pre id="selftest">,
// which tests read through headless chromium.
#pragma once

#include <string>

namespace semloc::harness {

struct ReportArgs {
  std::string input;
  std::string output;
  bool quiet = false;
};
int RunReportCommand(const ReportArgs& args);

// The markdown our commands write (paragraphs, "- " lists, pipe tables, **bold**,
// `code`) as HTML; tables are sortable.
std::string MarkdownToHtml(const std::string& markdown);

}  // namespace semloc::harness
