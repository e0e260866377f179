#include "core/sim/scanner.h"

#include <cmath>

#include "core/common/option_checks.h"
#include "core/geometry/angle.h"

namespace palletdock {
namespace {

bool InUnitInterval(double p) { return std::isfinite(p) && p >= 0.0 && p <= 1.0; }

}  // namespace

bool ScannerSpec::IsValid(std::string* error) const {
  if (name.empty()) return OptionError(error, "name: must not be empty");
  if (!(beams.beam_count >= 1 && beams.beam_count <= kMaxBeamsPerScan))
    return OptionError(
        error, "beams.beam_count: must be in [1, " + std::to_string(kMaxBeamsPerScan) + "]");
  if (!std::isfinite(beams.angle_min) || std::abs(beams.angle_min) > 2.0 * kPi)
    return OptionError(error, "beams.angle_min: must be a finite angle in [-2 pi, 2 pi]");
  if (!(std::isfinite(beams.angle_increment) && beams.angle_increment > 0.0))
    return OptionError(error, "beams.angle_increment: must be positive");
  if (beams.angle_increment * (beams.beam_count - 1) > 2.0 * kPi + 1e-9)
    return OptionError(error, "beams.angle_increment: the beams span more than a full turn");
  if (!(std::isfinite(beams.range_min) && beams.range_min >= 0.0))
    return OptionError(error, "beams.range_min: must be finite and >= 0");
  if (!(std::isfinite(beams.range_max) && beams.range_max > beams.range_min))
    return OptionError(error, "beams.range_max: must be finite and greater than range_min");
  if (!(std::isfinite(range_sigma) && range_sigma >= 0.0 && range_sigma < 1.0))
    return OptionError(error, "range_sigma: must be in [0, 1) m");
  if (!(std::isfinite(range_scale_error) && std::abs(range_scale_error) <= 0.1))
    return OptionError(error, "range_scale_error: must be within +-0.1");
  if (!(std::isfinite(range_offset) && std::abs(range_offset) <= 0.5))
    return OptionError(error, "range_offset: must be within +-0.5 m");
  if (!(std::isfinite(range_quantization) && range_quantization >= 0.0 && range_quantization < 1.0))
    return OptionError(error, "range_quantization: must be in [0, 1) m");
  // A probability of 1 would make every scan empty, which no scanner does.
  if (!(InUnitInterval(dropout_probability) && dropout_probability < 1.0))
    return OptionError(error, "dropout_probability: must be in [0, 1)");
  if (!(std::isfinite(beam_divergence) && beam_divergence >= 0.0 && beam_divergence <= 0.1))
    return OptionError(error, "beam_divergence: must be in [0, 0.1] rad");
  if (!(std::isfinite(exit_beam_width) && exit_beam_width >= 0.0 && exit_beam_width <= 0.1))
    return OptionError(error, "exit_beam_width: must be in [0, 0.1] m");
  if (!(footprint_rays >= 2 && footprint_rays <= 64))
    return OptionError(error, "footprint_rays: must be in [2, 64]");
  if (!InUnitInterval(mixed_pixel_probability))
    return OptionError(error, "mixed_pixel_probability: must be in [0, 1]");
  if (!(std::isfinite(mixed_pixel_min_separation) && mixed_pixel_min_separation > 0.0))
    return OptionError(error, "mixed_pixel_min_separation: must be positive");
  if (!(std::isfinite(mixed_pixel_max_separation) &&
        mixed_pixel_max_separation > mixed_pixel_min_separation))
    return OptionError(error,
                       "mixed_pixel_max_separation: must be finite and above the min separation");
  if (!(std::isfinite(scan_period) && scan_period >= 0.0))
    return OptionError(error, "scan_period: must be finite and >= 0");
  return true;
}

// Beam layout, scan time and range units follow the SICK devices. No
// datasheet gives divergence, dropout or mixed-pixel rates for them: those
// are modelling choices, commented where set, meant to be of the order real
// scanners show rather than a calibration of either device.
ScannerSpec SickS3000() {
  ScannerSpec spec;
  spec.name = "s3000";
  spec.beams.angle_min = DegToRad(-95.0);
  spec.beams.angle_increment = DegToRad(0.25);
  spec.beams.beam_count = 761;
  spec.beams.range_min = 0.1;
  spec.beams.range_max = 30.0;
  // The localizer's design figure (docs/accuracy.md: 10 mm range noise).
  spec.range_sigma = 0.01;
  // The S3000 measured-data telegram gives distances as 13-bit centimetres.
  spec.range_quantization = 0.01;
  // One beam in a hundred lost on dark or shiny spots.
  spec.dropout_probability = 0.01;
  // Safety scanners make neighbouring footprints overlap so that no gap is
  // left between beams: taken as twice the 0.25 deg step, from a 1 cm exit
  // aperture.
  spec.beam_divergence = DegToRad(0.5);
  spec.exit_beam_width = 0.01;
  // About a third of the scans of an edge beam come back smeared; echoes
  // merge within about the length of a 5 ns pulse (0.75 m).
  spec.mixed_pixel_probability = 0.3;
  spec.scan_period = 0.08;
  return spec;
}

ScannerSpec SickS3000Field() {
  ScannerSpec spec = SickS3000();
  spec.name = "s3000-field";
  // Real S3000 scans of EUR pallets: the front blocks at 0.65 m stood 5-6 %
  // wider apart than the pallet's drawing and at 1.6 m as drawn, which a
  // range offset of 2-3 cm explains; per-beam spread over 4 scans
  // 12 mm (median), in whole centimetres.
  spec.range_offset = 0.02;
  spec.range_scale_error = 0.005;
  spec.range_sigma = 0.012;
  spec.dropout_probability = 0.03;
  spec.mixed_pixel_probability = 0.5;
  return spec;
}

ScannerSpec SickOem1000() {
  ScannerSpec spec;
  spec.name = "oem1000";
  // 2880 beams over a full turn, angles in (-pi, pi] like every frame here.
  spec.beams.angle_increment = DegToRad(0.125);
  spec.beams.angle_min = -kPi + spec.beams.angle_increment;
  spec.beams.beam_count = 2880;
  spec.beams.range_min = 0.5;
  spec.beams.range_max = 30.0;
  spec.range_sigma = 0.01;
  spec.range_quantization = 1.0 / 256.0;
  spec.dropout_probability = 0.01;
  // Footprints overlapping by the same factor of two as the S3000's.
  spec.beam_divergence = DegToRad(0.25);
  spec.exit_beam_width = 0.01;
  spec.mixed_pixel_probability = 0.3;
  spec.scan_period = 0.2;
  return spec;
}

std::vector<std::string> ScannerNames() { return {"s3000", "s3000-field", "oem1000"}; }

StatusOr<ScannerSpec> ScannerByName(const std::string& name) {
  if (name == "s3000") return SickS3000();
  if (name == "s3000-field") return SickS3000Field();
  if (name == "oem1000") return SickOem1000();
  std::string known;
  for (const std::string& n : ScannerNames()) known += (known.empty() ? "" : ", ") + n;
  return Status::NotFound("unknown scanner '" + name + "' (known scanners: " + known + ")");
}

}  // namespace palletdock
