#ifndef PALLETDOCK_CORE_MODEL_PALLET_MODEL_H_
#define PALLETDOCK_CORE_MODEL_PALLET_MODEL_H_

#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/geometry/pose2d.h"
#include "core/geometry/segment2d.h"
#include "core/model/entry_face.h"

namespace palletdock {

// One rectangular footprint that the scan plane cuts (a block or a stringer),
// in the pallet frame of docs/formats.md: x from the front face into the pallet.
struct PalletBlock {
  double x = 0.0;      // centre
  double y = 0.0;      // centre
  double depth = 0.0;  // extent along x
  double width = 0.0;  // extent along y
};

// A pallet type as the scan plane sees it. Immutable once created; create
// through Create() so every model in the system has passed validation.
class PalletModel {
 public:
  // Validates the blocks (positive finite sizes, no overlaps, front face at
  // x = 0) and the entry faces (at least one, none twice) and builds the
  // face segments. Errors name the offending block or face.
  static StatusOr<PalletModel> Create(std::string name, bool symmetric_half_turn,
                                      std::vector<PalletBlock> blocks,
                                      std::vector<EntryFace> entry_faces = DefaultEntryFaces());

  const std::string& name() const { return name_; }
  bool symmetric_half_turn() const { return symmetric_half_turn_; }
  const std::vector<PalletBlock>& blocks() const { return blocks_; }
  // The faces a fork may enter, in the order the model declares them.
  const std::vector<EntryFace>& entry_faces() const { return entry_faces_; }
  bool HasEntryFace(EntryFace face) const;

  // Where `face`'s entry frame sits in the model frame: the centre of the
  // face on the model's near side (x = 0 for kShort, y = min_y for kLong),
  // x pointing into the pallet. The reported pose of a pallet entered at
  // `face` is this frame in the LIDAR frame (docs/formats.md).
  Pose2d EntryFrame(EntryFace face) const;

  // The same blocks drawn in `face`'s entry frame (front face at x = 0,
  // centred on y = 0), with that face as its only entry face: the localizer
  // fits and tests a pallet entered at `face` with it.
  PalletModel FaceView(EntryFace face) const;

  // The four faces of every block, with outward normals, in the pallet frame.
  const std::vector<Segment2d>& segments() const { return segments_; }

  // Bounding box of all blocks in the pallet frame.
  double min_x() const { return min_x_; }
  double max_x() const { return max_x_; }
  double min_y() const { return min_y_; }
  double max_y() const { return max_y_; }
  double Depth() const { return max_x_ - min_x_; }
  double Width() const { return max_y_ - min_y_; }
  // Radius of the circle about the pallet origin that holds every block.
  double BoundingRadius() const;

  // For a half-turn symmetric model, the other pose describing the same pallet
  // (origin at the centre of the opposite face). For others, `pose` itself.
  Pose2d EquivalentPose(const Pose2d& pose) const;

  // Of `pose` and its half-turn equivalent, the one whose front face is nearer
  // to `sensor` (docs/formats.md: the reported pose of a symmetric model).
  Pose2d CanonicalPose(const Pose2d& pose,
                       const Eigen::Vector2d& sensor = Eigen::Vector2d::Zero()) const;

  // The model's segments transformed into the parent frame by `pose`.
  std::vector<Segment2d> SegmentsAt(const Pose2d& pose) const;

 private:
  PalletModel() = default;

  std::string name_;
  bool symmetric_half_turn_ = false;
  std::vector<PalletBlock> blocks_;
  std::vector<EntryFace> entry_faces_;
  std::vector<Segment2d> segments_;
  double min_x_ = 0.0, max_x_ = 0.0, min_y_ = 0.0, max_y_ = 0.0;
};

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_MODEL_PALLET_MODEL_H_
