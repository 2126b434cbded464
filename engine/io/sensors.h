// Sensor logs beside the event stream: IMU, odometry (CSV), and the time rule
// shared by every CSV log. Layouts are documented in docs/FORMATS.md.
//
// Time column: a name ending in _us / _ms / _s states the unit; otherwise a
// column holding fractional values is in seconds and an integer one in us.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "engine/core/status.h"
#include "engine/io/csv_table.h"
#include "engine/io/recording.h"

namespace saccade::io {

struct OdometrySample {
  int64_t t_us = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();          // in the odometry's world frame
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // world_from_body
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();        // linear velocity, world frame
  bool has_velocity = false;
};

// IMU CSV: t, gyro_x, gyro_y, gyro_z (rad/s), accel_x, accel_y, accel_z (m/s^2),
// optional temperature_c. Without a header the columns are in that order.
Result<std::vector<ImuSample>> ReadImuCsv(const std::string& path);
Status WriteImuCsv(const std::string& path, const std::vector<ImuSample>& samples);

// Odometry CSV: t, px, py, pz, qx, qy, qz, qw, optional vx, vy, vz. Without a
// header: that order (the Event Camera Dataset's groundtruth.txt, t in s).
Result<std::vector<OdometrySample>> ReadOdometryCsv(const std::string& path);
Status WriteOdometryCsv(const std::string& path, const std::vector<OdometrySample>& samples);

// The time column of a table and its scale to microseconds (rule above).
struct TimeColumn {
  int col = -1;
  double to_us = 1.0;
};
Result<TimeColumn> FindTimeColumn(const CsvTable& table);
// Reads row `r` of the time column in us; rows must not go back in time.
Result<int64_t> TimeAt(const CsvTable& table, const TimeColumn& tc, size_t row);

}  // namespace saccade::io
