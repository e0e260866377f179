#ifndef PALLETDOCK_CORE_SIM_SCANNER_H_
#define PALLETDOCK_CORE_SIM_SCANNER_H_

#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/scan/laser_scan.h"

namespace palletdock {

// What a simulated planar scanner is: its beams and the ways its ranges
// depart from the truth. The defaults are a perfect scanner; the presets
// below carry datasheet-like figures.
struct ScannerSpec {
  std::string name = "custom";
  BeamGeometry beams;

  // Standard deviation of the Gaussian range noise, metres.
  double range_sigma = 0.0;
  // Systematic range errors of a real unit: reported = true * (1 + scale) +
  // offset, before noise and quantisation. Real scanners are calibrated to a
  // few centimetres on white targets; on dark or worn wood the offset grows.
  double range_scale_error = 0.0;
  double range_offset = 0.0;
  // Ranges are reported as multiples of this (the interface's unit); 0 = exact.
  double range_quantization = 0.0;
  // Chance that a beam which hits something returns nothing (dark or shiny
  // spots, weak echoes), independently per beam and scan.
  double dropout_probability = 0.0;

  // Full divergence angle of the beam, radians, and the beam's width where it
  // leaves the scanner, metres: the footprint at range r is
  // exit_beam_width + r * beam_divergence wide.
  double beam_divergence = 0.0;
  double exit_beam_width = 0.0;
  // Rays traced across the footprint to find depth edges inside it.
  int footprint_rays = 7;
  // When the footprint falls on two solids whose ranges differ by more than
  // mixed_pixel_min_separation, a scan returns with this probability a range
  // between the two surfaces instead of the one under the beam's centre.
  // Surfaces farther apart than mixed_pixel_max_separation give two distinct
  // echoes (the pulse is shorter than their distance), never a mixed one.
  double mixed_pixel_probability = 0.0;
  double mixed_pixel_min_separation = 0.05;
  double mixed_pixel_max_separation = 0.75;

  // Time between consecutive scans, seconds; stamps of simulated scans.
  double scan_period = 0.1;
  // No-return beams are written as NaN if set, else as range_max + 1 m
  // (finite, so a scan survives JSON, and still a no-return by docs/formats.md).
  bool no_return_as_nan = false;

  // Checks every field; the message names the first bad one.
  bool IsValid(std::string* error) const;
};

// SICK S3000 safety scanner as the paper used: 190 deg at 0.25 deg (761 beams),
// 80 ms scan time, measured data in whole centimetres. range_max 30 m is
// taken as the usable range on ordinary (not retro-reflective) surfaces; the
// localizer works within 5 m, so nothing here depends on the exact figure.
ScannerSpec SickS3000();

// SICK LD-OEM1000 of the paper: 360 deg at 0.125 deg (2880 beams), 5 Hz head,
// 1/256 m range resolution, range_max 30 m as for the S3000.
ScannerSpec SickOem1000();

// The S3000 as real scans of EUR pallets in a warehouse showed it: ranges
// 2 cm long on the blocks' wood, 0.5 % scale error, 12 mm noise per scan,
// centimetre units, more mixed pixels at block edges and more dropouts.
ScannerSpec SickS3000Field();

// A preset by name: "s3000", "s3000-field" or "oem1000". NotFound lists the known names.
StatusOr<ScannerSpec> ScannerByName(const std::string& name);

// Names accepted by ScannerByName, in a stable order.
std::vector<std::string> ScannerNames();

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_SIM_SCANNER_H_
