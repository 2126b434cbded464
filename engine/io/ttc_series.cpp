#include "engine/io/ttc_series.h"

#include <cmath>
#include <limits>

#include "engine/io/csv_table.h"

namespace saccade::io {

Result<TtcSeries> ReadTtcCsv(const std::string& path) {
  auto table = CsvTable::Read(path);
  if (!table.ok()) return table.status();
  auto tc = table->require({"t_us"});
  if (!tc.ok()) return tc.status();
  auto vc = table->require({"ttc_s"});
  if (!vc.ok()) return vc.status();
  TtcSeries s;
  for (size_t r = 0; r < table->rows(); ++r) {
    auto t = table->number(r, *tc);
    if (!t.ok()) return t.status();
    const std::string& v = table->text(r, *vc);
    double ttc = std::numeric_limits<double>::infinity();
    if (v.empty()) {
      ttc = std::numeric_limits<double>::quiet_NaN();  // an estimate that could not be made
    } else if (v != "inf") {
      auto n = table->number(r, *vc);
      if (!n.ok()) return n.status();
      ttc = *n;
    }
    const int64_t tu = static_cast<int64_t>(std::llround(*t));
    if (!s.t_us.empty() && tu < s.t_us.back())
      return Status::InvalidArgument(path + ": line " + std::to_string(r + 2) + ": t_us goes backwards");
    s.t_us.push_back(tu);
    s.ttc_s.push_back(ttc);
  }
  return s;
}

}  // namespace saccade::io
