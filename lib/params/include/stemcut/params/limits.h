// Compile-time hard limits of the harvester controller, in one place.
//
// Every tuned parameter set is checked against these: a set can tighten a
// limit (choose a smaller on-time, a narrower range), never loosen it. Each
// limit gives its unit, its range and why it has that value. Freestanding:
// included by the firmware and by the host tools alike.
#pragma once

#include <cstdint>

namespace stemcut::limits {

// Laser on-time per cut, s. The slowest cut in the paper's trials is 13.9 s
// (0.1 mm spot); 30 s leaves 2x for thick stems, and caps the heat put into a
// stuck or missing stem. The firmware cuts the laser at this time regardless.
inline constexpr float kMaxLaserOnTimeS = 30.0f;
inline constexpr float kMinLaserOnTimeS = 0.5f;  // shorter cannot cut any stem

// Spot diameter on the stem, mm: from the smallest spot the optics reach
// (≈ 0.09 mm waist) to the largest tested (3.8 mm).
inline constexpr float kMinSpotDiameterMm = 0.05f;
inline constexpr float kMaxSpotDiameterMm = 4.0f;

// Lens-to-stem distance, mm: the lens stage's mechanical range around the
// 300 mm focal length.
inline constexpr float kMinLensDistanceMm = 200.0f;
inline constexpr float kMaxLensDistanceMm = 400.0f;

// Lateral speed of the lens stage, mm/s: the stage's rated maximum (the
// paper sweeps 10–96 mm/s).
inline constexpr float kMinLateralSpeedMmS = 1.0f;
inline constexpr float kMaxLateralSpeedMmS = 150.0f;

// Lateral stroke of the spot, mm: the lens stage travel is 5 mm.
inline constexpr float kMinLateralStrokeMm = 0.5f;
inline constexpr float kMaxLateralStrokeMm = 5.0f;

// Approach offsets below the fruit's lower bound and above its top, mm:
// bounded by the gantry's 480 mm stroke and the tool's reach.
inline constexpr float kMinApproachMm = 5.0f;
inline constexpr float kMaxApproachMm = 100.0f;

// Trapper servo angle, degrees: the servo's mechanical range.
inline constexpr float kMinTrapperAngleDeg = 0.0f;
inline constexpr float kMaxTrapperAngleDeg = 180.0f;

// Photo-interrupter debounce, ms: a 25 mm fruit falling past a beam breaks it
// for > 10 ms, so a longer debounce could miss it.
inline constexpr uint16_t kMinBeamDebounceMs = 1;
inline constexpr uint16_t kMaxBeamDebounceMs = 10;

}  // namespace stemcut::limits
