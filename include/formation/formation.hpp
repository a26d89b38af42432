#pragma once
/// \file formation.hpp
/// Umbrella header: every module of the formation library.
///
/// formation: a header-only C++17 implementation of RBF-BSMC, the formation controller of
/// Bui & Phung, "Radial Basis Function Neural Networks for Formation Control of Unmanned
/// Aerial Vehicles", Robotica 2024, with its baselines. Depends on Eigen 3.4 only.

#include "formation/types.hpp"
#include "formation/fields.hpp"
#include "formation/random.hpp"
#include "formation/rotors.hpp"
#include "formation/quadrotor.hpp"
#include "formation/rigid_body.hpp"
#include "formation/dryden.hpp"
#include "formation/series.hpp"
#include "formation/wind.hpp"
#include "formation/sensors.hpp"
#include "formation/physical_plant.hpp"
#include "formation/trajectory.hpp"
#include "formation/virtual_leader.hpp"
#include "formation/schedule.hpp"
#include "formation/ground.hpp"
#include "formation/clearance.hpp"
#include "formation/position_loop.hpp"
#include "formation/estimator.hpp"
#include "formation/bsmc_position.hpp"
#include "formation/rbf_estimator.hpp"
#include "formation/rbf_bsmc.hpp"
#include "formation/robust_rbf.hpp"
#include "formation/disturbance_observer.hpp"
#include "formation/converter.hpp"
#include "formation/attitude_control.hpp"
#include "formation/robust_attitude.hpp"
#include "formation/vehicle.hpp"
#include "formation/controller.hpp"
#include "formation/closed_loop.hpp"
#include "formation/downwash.hpp"
#include "formation/smc_position.hpp"
#include "formation/qp_box.hpp"
#include "formation/mpc_position.hpp"
#include "formation/registry.hpp"
#include "formation/validate.hpp"
#include "formation/network.hpp"
#include "formation/coupling.hpp"
#include "formation/assignment.hpp"
#include "formation/spatial_grid.hpp"

#define FORMATION_VERSION_MAJOR 0
#define FORMATION_VERSION_MINOR 1
#define FORMATION_VERSION_PATCH 0
