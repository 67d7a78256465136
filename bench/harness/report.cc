#include "bench/harness/report.h"

#include <boost/archive/iterators/base64_from_binary.hpp>
#include <boost/archive/iterators/transform_width.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "bench/harness/metrics.h"
#include "bench/harness/statistics.h"
#include "core/csv.h"
#include "core/output_files.h"
#include "core/error.h"
#include "core/json_int.h"

namespace semloc::harness {
namespace {

namespace fs = std::filesystem;

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Base64(const std::string& bytes) {
  using namespace boost::archive::iterators;
  using It = base64_from_binary<transform_width<std::string::const_iterator, 6, 8>>;
  std::string out(It(bytes.begin()), It(bytes.end()));
  out.append((3 - bytes.size() % 3) % 3, '=');
  return out;
}

std::string ReadOrThrow(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw InputError(p.string(), 0, "cannot read");
  return std::string(std::istreambuf_iterator<char>(f), {});
}

nlohmann::json ReadJsonFile(const fs::path& p) {
  try {
    return nlohmann::json::parse(ReadOrThrow(p));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(p.string(), 0, std::string("not valid JSON: ") + e.what());
  }
}

// **bold** and `code` inside escaped text.
std::string Inline(const std::string& text) {
  std::string s = Escape(text), out;
  bool bold = false, code = false;
  for (size_t i = 0; i < s.size(); ++i) {
    if (!code && s.compare(i, 2, "**") == 0) {
      out += bold ? "</b>" : "<b>";
      bold = !bold;
      ++i;
    } else if (s[i] == '`') {
      out += code ? "</code>" : "<code>";
      code = !code;
    } else {
      out += s[i];
    }
  }
  if (bold) out += "</b>";
  if (code) out += "</code>";
  return out;
}

std::vector<std::string> TableCells(const std::string& line) {
  std::vector<std::string> cells;
  std::string t = line;
  if (!t.empty() && t.front() == '|') t.erase(0, 1);
  if (!t.empty() && t.back() == '|') t.pop_back();
  size_t start = 0;
  for (size_t i = 0; i <= t.size(); ++i)
    if (i == t.size() || t[i] == '|') {
      std::string c = t.substr(start, i - start);
      c.erase(0, c.find_first_not_of(' '));
      c.erase(c.find_last_not_of(' ') + 1);
      cells.push_back(c);
      start = i + 1;
    }
  return cells;
}

// A sortable table; a cell's sort key is its leading number where it has one.
std::string Table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                  bool cells_are_html = false) {
  std::string h = "<div class=\"scroll\"><table class=\"sortable\"><thead><tr>";
  for (const std::string& c : header) h += "<th title=\"click to sort\">" + Inline(c) + "</th>";
  h += "</tr></thead><tbody>\n";
  for (const auto& r : rows) {
    h += "<tr>";
    for (const std::string& c : r) h += "<td>" + (cells_are_html ? c : Inline(c)) + "</td>";
    h += "</tr>\n";
  }
  return h + "</tbody></table></div>\n";
}

std::string Image(const fs::path& png, const std::string& alt) {
  return "<figure><img alt=\"" + Escape(alt) + "\" src=\"data:image/png;base64," + Base64(ReadOrThrow(png)) +
         "\"><figcaption>" + Escape(alt) + "</figcaption></figure>\n";
}

const char kStyle[] = R"(<style>
body{font-family:system-ui,sans-serif;margin:2em auto;max-width:1300px;color:#222;padding:0 1em}
h1{font-size:1.5em}h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ddd}
table{border-collapse:collapse;margin:.6em 0;font-size:.88em}
th,td{border:1px solid #ccc;padding:.25em .55em;text-align:left}
th{background:#f2f2f2;cursor:pointer;user-select:none}th.asc:after{content:" \25B2"}th.desc:after{content:" \25BC"}
tbody tr:nth-child(even){background:#fafafa}
img,video{max-width:100%;border:1px solid #ddd}figure{margin:.8em 0}figcaption{font-size:.85em;color:#555}
.scroll{overflow-x:auto}summary{cursor:pointer;margin:.4em 0}
pre{background:#f6f6f6;padding:.6em;overflow:auto;font-size:.85em}code{background:#f3f3f3}
</style>
)";

// Sorting, and the self-test of report.html#selftest.
const char kScript[] = R"(<script>
window.reportErrors = [];
window.addEventListener('error', function (e) { window.reportErrors.push(String(e.message)); });
function sortKey(cell) {
  var t = cell.textContent.trim(), n = parseFloat(t);
  return isNaN(n) ? {n: null, s: t} : {n: n, s: t};
}
function sortTable(th) {
  var table = th.closest('table'), body = table.tBodies[0], col = th.cellIndex;
  var asc = !th.classList.contains('asc');
  Array.prototype.forEach.call(table.tHead.rows[0].cells, function (c) { c.classList.remove('asc', 'desc'); });
  th.classList.add(asc ? 'asc' : 'desc');
  var rows = Array.prototype.slice.call(body.rows);
  rows.sort(function (a, b) {
    var x = sortKey(a.cells[col]), y = sortKey(b.cells[col]), c;
    if (x.n !== null && y.n !== null) c = x.n - y.n;
    else if (x.n !== null) return -1;
    else if (y.n !== null) return 1;
    else c = x.s.localeCompare(y.s);
    return asc ? c : -c;
  });
  rows.forEach(function (r) { body.appendChild(r); });
}
document.addEventListener('click', function (e) {
  if (e.target.tagName === 'TH' && e.target.closest('table.sortable')) sortTable(e.target);
});
window.addEventListener('load', function () {
  if (location.hash !== '#selftest') return;
  var images = Array.prototype.slice.call(document.images);
  var decoded = images.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
  var tables = 0, sorted = 0;
  document.querySelectorAll('table.sortable').forEach(function (table) {
    var body = table.tBodies[0];
    if (!body || body.rows.length < 2) return;
    for (var col = 0; col < table.tHead.rows[0].cells.length; ++col) {
      var numeric = Array.prototype.every.call(body.rows, function (r) { return sortKey(r.cells[col]).n !== null; });
      if (!numeric) continue;
      tables++;
      var th = table.tHead.rows[0].cells[col], ok = true;
      [true, false].forEach(function (asc) {
        sortTable(th);
        var v = Array.prototype.map.call(body.rows, function (r) { return sortKey(r.cells[col]).n; });
        for (var i = 1; i < v.length; ++i) if (asc ? v[i] < v[i - 1] : v[i] > v[i - 1]) ok = false;
      });
      if (ok) sorted++;
      return;
    }
  });
  var nav = performance.getEntriesByType('navigation')[0];
  var out = document.createElement('pre');
  out.id = 'selftest';
  out.textContent = 'images ' + decoded + '/' + images.length + ' decoded; tables ' + sorted + '/' + tables +
      ' sorted; errors ' + window.reportErrors.length + '; load ' +
      Math.round(nav ? nav.loadEventStart : performance.now()) + ' ms';
  document.body.appendChild(out);
});
</script>
)";

std::string Page(const std::string& title, const std::string& body) {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + Escape(title) + "</title>\n" +
         kStyle + kScript + "</head><body>\n<h1>" + Escape(title) + "</h1>\n" + body +
         "<p style=\"color:#777;font-size:.8em\">semloc report</p>\n</body></html>\n";
}

std::string Fixed(const nlohmann::json& v, const char* format) {
  if (!v.is_number()) return "-";
  std::string s;
  AppendF(&s, format, v.get<double>());
  return s;
}

// "semloc 0.1.0, commit C (Release)" from a file's "semloc" provenance; "-" before it was recorded.
std::string MadeBy(const nlohmann::json& j) {
  const nlohmann::json p = j.value("semloc", nlohmann::json::object());
  if (p.empty()) return "-";
  return "semloc " + p.value("version", "?") + ", commit " + p.value("commit", "?") + " (" + p.value("build_type", "?") + ")";
}

std::string RunReport(const fs::path& dir, const fs::path& output) {
  const nlohmann::json m = ReadJsonFile(dir / "metrics.json");
  std::string body;
  auto at = [&](const char* pointer) {
    const nlohmann::json::json_pointer p(pointer);
    return m.contains(p) ? m.at(p) : nlohmann::json();
  };
  body += "<h2>Summary</h2>\n";
  std::vector<std::vector<std::string>> rows = {
      {"scenario, seed", m.value("scenario", "") + ", seed " + std::to_string(m.value("seed", 0ULL))},
      {"method", m.value("method", "") + " (features: " + m.value("features", "") + ")"},
      {"frames", std::to_string(m.value("frames", 0))},
      {"made by", MadeBy(m)},
      {"converged after (s)", Fixed(at("/convergence_time_s"), "%.1f")},
      {"position error after convergence (m): mean / rmse / p95 / max",
       Fixed(at("/position_error_m/mean"), "%.3f") + " / " + Fixed(at("/position_error_m/rmse"), "%.3f") + " / " +
           Fixed(at("/position_error_m/p95"), "%.3f") + " / " + Fixed(at("/position_error_m/max"), "%.3f")},
      {"orientation error after convergence (rad): mean", Fixed(at("/orientation_error_rad/mean"), "%.4f")},
      {"lost frames / localized frames > 1 m off", Fixed(at("/lost_frames"), "%.0f") + " / " + Fixed(at("/frames_over_1m"), "%.0f")},
      {"whole-run position error (m): mean", Fixed(at("/whole_run/position_error_m/mean"), "%.3f")},
      {"position NEES (2: consistent)", Fixed(at("/position_nees/mean"), "%.2f")},
      {"real-time factor of the pipeline", Fixed(at("/realtime_factor"), "%.1f")},
  };
  if (m.contains("kidnap_recovery_s")) {
    std::string k;
    for (const auto& v : m.at("kidnap_recovery_s")) k += (k.empty() ? "" : ", ") + (v.is_number() ? Fixed(v, "%.1f") + " s" : std::string("not recovered"));
    if (!k.empty()) rows.push_back({"kidnap recoveries", k});
  }
  body += Table({"figure", "value"}, rows);
  if (m.contains("faults") && !m.at("faults").empty()) {
    std::vector<std::vector<std::string>> f;
    for (const auto& x : m.at("faults")) {
      f.push_back({x.value("type", ""), Fixed(x.at("t"), "%.1f"), Fixed(x.at("duration_s"), "%.1f"),
                   Fixed(x.at("/position_error_during_m/mean"_json_pointer), "%.3f"),
                   Fixed(x.at("/position_error_during_m/max"_json_pointer), "%.3f"),
                   Fixed(x.at("/position_error_after_m/mean"_json_pointer), "%.3f"), Fixed(x.at("recovery_s"), "%.1f")});
    }
    body += "<h2>Faults</h2>\n" +
            Table({"fault", "t (s)", "duration (s)", "error during: mean (m)", "max (m)", "10 s after: mean (m)",
                   "recovery (s)"}, f);
  }
  if (PathExists(dir / "timings.csv")) {
    CsvReader csv((dir / "timings.csv").string(), {"stage", "mean_ms", "p50_ms", "p95_ms", "max_ms", "count"});
    std::vector<std::vector<std::string>> t;
    while (csv.Next()) {
      csv.ExpectColumns(6);
      std::vector<std::string> r = {csv.String(0)};
      for (size_t c = 1; c < 5; ++c) {
        std::string v;
        AppendF(&v, "%.4f", csv.Double(c));
        r.push_back(v);
      }
      r.push_back(csv.String(5));
      t.push_back(r);
    }
    body += "<h2>Per-stage timing (ms per call)</h2>\n" + Table({"stage", "mean", "p50", "p95", "max", "calls"}, t);
  }
  body += "<h2>Plots</h2>\n";
  for (const char* png : {"trajectory.png", "errors.png"})
    if (PathExists(dir / png)) body += Image(dir / png, png);
  if (PathExists(dir / "video.mp4")) {
    const fs::path rel = fs::relative(fs::absolute(dir / "video.mp4"), fs::absolute(output).parent_path());
    body += "<h2>Video</h2>\n<video controls preload=\"metadata\" src=\"" + Escape(rel.generic_string()) +
            "\"></video>\n<p>" + Escape(rel.generic_string()) + " (linked, next to this page's run)</p>\n";
  }
  if (PathExists(dir / "scenario.yaml")) {
    body += "<h2>Scenario and options as run</h2>\n<details open><summary>scenario.yaml</summary><pre>" +
            Escape(ReadOrThrow(dir / "scenario.yaml")) + "</pre></details>\n";
  }
  return Page("semloc run: " + m.value("scenario", dir.filename().string()), body);
}

std::string SweepReport(const fs::path& dir) {
  if (!PathExists(dir / "summary.json")) {
    throw InputError((dir / "summary.json").string(), 0, "missing: run semloc sweep (or sweep merge) into this directory first");
  }
  const nlohmann::json s = ReadJsonFile(dir / "summary.json");
  std::string body;
  const auto keys = s.at("option_keys").get<std::vector<std::string>>();
  const auto metrics = s.at("metrics").get<std::vector<std::string>>();
  AppendF(&body, "<p>%d of %d cells. Each figure: estimate [%s]. Summarized by %s.</p>\n", JsonInt<int>(s, "cells_present"),
          JsonInt<int>(s, "cells"), Escape(s.at("interval").get<std::string>()).c_str(), Escape(MadeBy(s)).c_str());
  std::vector<std::string> header = {"config", "scenario"};
  header.insert(header.end(), keys.begin(), keys.end());
  header.push_back("seeds");
  header.insert(header.end(), metrics.begin(), metrics.end());
  std::vector<std::vector<std::string>> rows;
  for (const auto& g : s.at("configurations")) {
    std::vector<std::string> r = {std::to_string(JsonInt<int>(g, "config")), g.at("scenario").get<std::string>()};
    for (const auto& o : g.at("options")) r.push_back(o.get<std::string>());
    r.push_back(std::to_string(JsonInt<int>(g, "seeds")));
    for (const auto& i : g.at("intervals")) {
      Interval iv;
      iv.estimate = i.at(0).is_number() ? i.at(0).get<double>() : NAN;
      iv.lo = i.at(1).is_number() ? i.at(1).get<double>() : NAN;
      iv.hi = i.at(2).is_number() ? i.at(2).get<double>() : NAN;
      r.push_back(FormatInterval(iv, "%.3g"));
    }
    rows.push_back(r);
  }
  body += "<h2>Configurations</h2>\n" + Table(header, rows);
  if (PathExists(dir / "summary.md")) {
    const std::string md = ReadOrThrow(dir / "summary.md");
    const size_t paired = md.find("\nPaired against");
    if (paired != std::string::npos) body += "<h2>Paired comparisons</h2>\n" + MarkdownToHtml(md.substr(paired + 1));
  }
  std::vector<fs::path> pngs;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".png") pngs.push_back(e.path());
  std::sort(pngs.begin(), pngs.end());
  if (!pngs.empty()) body += "<h2>Plots</h2>\n";
  for (const fs::path& p : pngs) body += Image(p, p.filename().string());
  header = {"cell", "config", "scenario", "seed"};
  header.insert(header.end(), keys.begin(), keys.end());
  header.insert(header.end(), metrics.begin(), metrics.end());
  rows.clear();
  for (const auto& c : s.at("results")) {
    std::vector<std::string> r = {c.at("cell").get<std::string>(), std::to_string(JsonInt<int>(c, "config")),
                                  c.at("scenario").get<std::string>(), std::to_string(JsonInt<uint64_t>(c, "seed"))};
    for (const auto& o : c.at("options")) r.push_back(o.get<std::string>());
    for (const auto& v : c.at("values")) r.push_back(Fixed(v, "%.4g"));
    rows.push_back(r);
  }
  body += "<h2>Cells</h2>\n" + Table(header, rows);
  if (PathExists(dir / "sweep.json")) {
    body += "<h2>Sweep definition</h2>\n<details><summary>sweep.json: the cells and their options</summary><pre>" +
            Escape(ReadOrThrow(dir / "sweep.json")) + "</pre></details>\n";
  }
  return Page("semloc sweep: " + s.at("name").get<std::string>(), body);
}

}  // namespace

std::string MarkdownToHtml(const std::string& md) {
  std::string html, paragraph;
  std::vector<std::string> table_header;
  std::vector<std::vector<std::string>> table_rows;
  bool in_list = false, in_table = false;
  auto flush_paragraph = [&] {
    if (!paragraph.empty()) html += "<p>" + Inline(paragraph) + "</p>\n";
    paragraph.clear();
  };
  auto flush_table = [&] {
    if (in_table) html += Table(table_header, table_rows);
    in_table = false;
    table_header.clear();
    table_rows.clear();
  };
  auto flush_list = [&] {
    if (in_list) html += "</ul>\n";
    in_list = false;
  };
  size_t start = 0;
  while (start <= md.size()) {
    size_t end = md.find('\n', start);
    if (end == std::string::npos) end = md.size();
    const std::string line = md.substr(start, end - start);
    start = end + 1;
    if (!line.empty() && line[0] == '|') {
      flush_paragraph();
      flush_list();
      const std::vector<std::string> cells = TableCells(line);
      if (!in_table) {
        in_table = true;
        table_header = cells;
      } else if (!(cells.size() > 0 && cells[0].rfind("---", 0) == 0)) {
        table_rows.push_back(cells);
      }
      continue;
    }
    flush_table();
    if (line.rfind("- ", 0) == 0) {
      flush_paragraph();
      if (!in_list) html += "<ul>\n";
      in_list = true;
      html += "<li>" + Inline(line.substr(2)) + "</li>\n";
    } else if (line.rfind("#", 0) == 0) {
      flush_paragraph();
      flush_list();
      html += "<h2>" + Inline(line.substr(line.find_first_not_of('#'))) + "</h2>\n";
    } else if (line.find_first_not_of(' ') == std::string::npos) {
      flush_paragraph();
      flush_list();
    } else {
      paragraph += (paragraph.empty() ? "" : " ") + line;
    }
  }
  flush_paragraph();
  flush_list();
  flush_table();
  return html;
}

int RunReportCommand(const ReportArgs& a) {
  const fs::path in(a.input);
  std::string html;
  std::string kind;
  if (IsDirectory(in) && PathExists(in / "metrics.json")) {
    html = RunReport(in, a.output), kind = "run";
  } else if (IsDirectory(in) && PathExists(in / "sweep.json")) {
    html = SweepReport(in), kind = "sweep";
  } else if (IsRegularFile(in)) {
    const std::string md = ReadOrThrow(in);
    const size_t eol = md.find('\n');
    html = Page(md.substr(0, std::min<size_t>(eol == std::string::npos ? md.size() : eol, 80)), MarkdownToHtml(md));
    kind = "table";
  } else {
    throw InputError(a.input, 0,
                     "expected a run directory (metrics.json), a sweep directory (sweep.json) or a table a command "
                     "wrote with -o (reloc eval, reloc replay, reloc channels, ablate)");
  }
  WriteFileAtomically(a.output, html);
  if (!a.quiet) std::printf("semloc report: %s report of %s -> %s (%zu bytes)\n", kind.c_str(), a.input.c_str(), a.output.c_str(), html.size());
  return 0;
}

}  // namespace semloc::harness
