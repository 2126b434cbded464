#include "engine/core/atomic_file.h"
#include "engine/io/sensors.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace saccade::io {

Result<TimeColumn> FindTimeColumn(const CsvTable& t) {
  static const std::vector<std::pair<std::string, double>> kNamed = {
      {"t_us", 1.0}, {"timestamp_us", 1.0}, {"time_us", 1.0}, {"t_ms", 1e3}, {"time_ms", 1e3},
      {"t_s", 1e6},  {"timestamp_s", 1e6},  {"time_s", 1e6}};
  for (const auto& [name, scale] : kNamed) {
    const int c = t.column({name});
    if (c >= 0) return TimeColumn{c, scale};
  }
  auto c = t.require({"t", "ts", "timestamp", "time", "#timestamp"});
  if (!c.ok()) return c.status();
  TimeColumn tc{*c, 1.0};
  for (size_t r = 0; r < t.rows(); ++r) {
    if (t.text(r, *c).find_first_of(".eE") != std::string::npos) {
      tc.to_us = 1e6;
      break;
    }
  }
  return tc;
}

Result<int64_t> TimeAt(const CsvTable& t, const TimeColumn& tc, size_t row) {
  auto v = t.number(row, tc.col);
  if (!v.ok()) return v.status();
  const int64_t us = std::llround(*v * tc.to_us);
  if (row > 0) {
    auto prev = t.number(row - 1, tc.col);
    if (prev.ok() && std::llround(*prev * tc.to_us) > us)
      return Status::BadInput(t.path() + ": line " + std::to_string(t.line(row)) + ": time goes backwards");
  }
  return us;
}

namespace {
Result<std::vector<int>> Columns(const CsvTable& t, const std::vector<std::vector<std::string>>& names) {
  std::vector<int> cols;
  for (const auto& aliases : names) {
    auto c = t.require(aliases);
    if (!c.ok()) return c.status();
    cols.push_back(*c);
  }
  return cols;
}
}  // namespace

Result<std::vector<ImuSample>> ReadImuCsv(const std::string& path) {
  auto t = CsvTable::Read(path, {"t", "gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"});
  if (!t.ok()) return t.status();
  auto tc = FindTimeColumn(*t);
  if (!tc.ok()) return tc.status();
  auto cols = Columns(*t, {{"gyro_x", "gx", "wx", "angular_velocity_x"},
                           {"gyro_y", "gy", "wy", "angular_velocity_y"},
                           {"gyro_z", "gz", "wz", "angular_velocity_z"},
                           {"accel_x", "ax", "acc_x", "linear_acceleration_x"},
                           {"accel_y", "ay", "acc_y", "linear_acceleration_y"},
                           {"accel_z", "az", "acc_z", "linear_acceleration_z"}});
  if (!cols.ok()) return cols.status();
  const int temp = t->column({"temperature_c", "temperature", "temp"});
  std::vector<ImuSample> out;
  out.reserve(t->rows());
  for (size_t r = 0; r < t->rows(); ++r) {
    ImuSample s;
    auto tu = TimeAt(*t, *tc, r);
    if (!tu.ok()) return tu.status();
    s.t_us = *tu;
    for (int k = 0; k < 6; ++k) {
      auto v = t->number(r, (*cols)[k]);
      if (!v.ok()) return v.status();
      (k < 3 ? s.gyro_rad_s[k] : s.accel_m_s2[k - 3]) = static_cast<float>(*v);
    }
    s.temperature_c = NAN;
    if (temp >= 0) {
      auto v = t->number(r, temp);
      if (!v.ok()) return v.status();
      s.temperature_c = static_cast<float>(*v);
    }
    out.push_back(s);
  }
  return out;
}

Status WriteImuCsv(const std::string& path, const std::vector<ImuSample>& samples) {
  std::ostringstream f;
  f << "t_us,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z,temperature_c\n" << std::setprecision(9);
  for (const auto& s : samples)
    f << s.t_us << ',' << s.gyro_rad_s[0] << ',' << s.gyro_rad_s[1] << ',' << s.gyro_rad_s[2] << ','
      << s.accel_m_s2[0] << ',' << s.accel_m_s2[1] << ',' << s.accel_m_s2[2] << ','
      << (std::isnan(s.temperature_c) ? 0.0f : s.temperature_c) << '\n';
  return WriteFileAtomically(path, f.str());
}

Result<std::vector<OdometrySample>> ReadOdometryCsv(const std::string& path) {
  auto t = CsvTable::Read(path, {"t", "px", "py", "pz", "qx", "qy", "qz", "qw"});
  if (!t.ok()) return t.status();
  auto tc = FindTimeColumn(*t);
  if (!tc.ok()) return tc.status();
  auto cols = Columns(*t, {{"px", "x", "position_x"}, {"py", "y", "position_y"}, {"pz", "z", "position_z"},
                           {"qx", "orientation_x"}, {"qy", "orientation_y"}, {"qz", "orientation_z"},
                           {"qw", "orientation_w"}});
  if (!cols.ok()) return cols.status();
  const int vx = t->column({"vx", "velocity_x"}), vy = t->column({"vy", "velocity_y"}), vz = t->column({"vz", "velocity_z"});
  std::vector<OdometrySample> out;
  for (size_t r = 0; r < t->rows(); ++r) {
    OdometrySample s;
    auto tu = TimeAt(*t, *tc, r);
    if (!tu.ok()) return tu.status();
    s.t_us = *tu;
    double v[7];
    for (int k = 0; k < 7; ++k) {
      auto x = t->number(r, (*cols)[k]);
      if (!x.ok()) return x.status();
      v[k] = *x;
    }
    s.position_m = {v[0], v[1], v[2]};
    s.orientation = Eigen::Quaterniond(v[6], v[3], v[4], v[5]);
    const double norm = s.orientation.norm();
    if (!(norm > 1e-9))
      return Status::BadInput(path + ": line " + std::to_string(t->line(r)) + ": orientation quaternion is zero");
    s.orientation.normalize();
    if (vx >= 0 && vy >= 0 && vz >= 0) {
      auto a = t->number(r, vx), b = t->number(r, vy), c = t->number(r, vz);
      if (!a.ok()) return a.status();
      if (!b.ok()) return b.status();
      if (!c.ok()) return c.status();
      s.velocity_m_s = {*a, *b, *c};
      s.has_velocity = true;
    }
    out.push_back(s);
  }
  return out;
}

Status WriteOdometryCsv(const std::string& path, const std::vector<OdometrySample>& samples) {
  std::ostringstream f;
  f << "t_us,px,py,pz,qx,qy,qz,qw,vx,vy,vz\n" << std::setprecision(12);
  for (const auto& s : samples) {
    const auto& q = s.orientation;
    f << s.t_us << ',' << s.position_m.x() << ',' << s.position_m.y() << ',' << s.position_m.z() << ',' << q.x() << ','
      << q.y() << ',' << q.z() << ',' << q.w() << ',' << s.velocity_m_s.x() << ',' << s.velocity_m_s.y() << ','
      << s.velocity_m_s.z() << '\n';
  }
  return WriteFileAtomically(path, f.str());
}

}  // namespace saccade::io
