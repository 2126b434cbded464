// The built-in scenarios (one file each).
#pragma once

#include <memory>

#include "engine/sim/scenario.h"

namespace saccade::sim {

std::unique_ptr<Scenario> MakeForwardCollision();
std::unique_ptr<Scenario> MakeSlider();
std::unique_ptr<Scenario> MakeCalibrationRig();
std::unique_ptr<Scenario> MakeCarPark();
std::unique_ptr<Scenario> MakeDroneObstacle();
std::unique_ptr<Scenario> MakeVentralLanding();

// Helpers shared by the scenarios.
// A pinhole camera of the given horizontal field of view, principal point at the centre.
CameraModel CameraWithFov(int width, int height, double hfov_deg);
// World frames here: x right, y down, z forward. A horizontal ground plane at height y.
Object Ground(double y, TexturePtr texture);
// A vertical rectangle (wall, backdrop): corner at `origin`, spanning `along` (unit) for `length`
// metres and down (y) for `height` metres.
Object Wall(const Eigen::Vector3d& origin, const Eigen::Vector3d& along, double length, double height,
            TexturePtr texture);
// A car body: box of the given size whose rear (-z face) shows CarRear, standing on the ground at y_ground.
Object Car(const std::string& name, const Eigen::Vector3d& rear_centre_on_ground, double width, double height,
           double length, Rgb body, Motion motion_of_centre_from_start, int track_id);

}  // namespace saccade::sim
