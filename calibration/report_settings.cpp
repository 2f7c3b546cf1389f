#include "calibration/report_settings.hpp"

namespace granseg::calibration {

ReportSettings read_report_settings(const Json& block, Json& resolved) {
  resolved = Json::object();
  const JsonReader report(block, "/report", resolved);
  ReportSettings s;
  s.calibration = parse_bed_calibration_settings(report);
  s.plots = report.boolean("plots", true);
  s.python = report.string("python", default_plot_python);
  s.plot_script = report.string("plot_script", "");
  s.realisations = report.integer("realisations", 1, 1, max_realisations);
  report.finish();
  return s;
}

ReportSettings read_report_settings(const CaseDocument& doc, Json& resolved) {
  return read_report_settings(doc.has_block("report") ? doc.source().at("report") : Json::object(), resolved);
}

}  // namespace granseg::calibration
