#pragma once
// The model's face surface for the point-light renderer's depth pass (thesis 5.2.3): a
// triangle mesh whose vertices are the shape model's points (all but LT and the upper-incisor
// point, which are inside the mouth), so that it deforms with α exactly as the points do.
//
// Built once on the mean shape X0: the points are unwrapped on a vertical cylinder around the
// head, triangulated there by Delaunay (Bowyer-Watson), then the triangles that close the open
// mouth and the over-long triangles of the border are removed. Saved in the model folder as
// mesh.tsv (docs/notes-fit.md).

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "tracker/model/shape_model.h"

namespace plavis::tracker {

struct FaceMeshOptions {
  /// Names of the inner lip contour's points start with this, and their order by name is the
  /// order along the contour (the lip model of corpora/speaker: lip_inner_00 ... lip_inner_11,
  /// from the right corner over the upper lip and back along the lower lip). Triangles made of
  /// lip points only whose centroid lies inside that contour close the mouth and are removed,
  /// so that the incisors show through the opening. No such point: nothing is cut.
  std::string inner_lip_prefix = "lip_inner_";
  /// A triangle with an edge on the border of the mesh longer than this factor times the
  /// median edge length of the triangulation is removed, repeatedly (the Delaunay
  /// triangulation covers the convex hull of the unwrapped points: this erodes the long thin
  /// triangles that bridge its concave parts, e.g. between the temples and the cheeks).
  double max_border_edge_factor = 2.5;
  /// Throws core::InputError naming the parameter at fault and what is expected.
  void Check() const;
};

/// Triangles indexing ShapeModel::points(), counter-clockwise seen from outside the face
/// (normals (b − a) × (c − a) pointing away from the head's vertical axis, +z on the face).
struct FaceMesh {
  std::vector<std::array<int, 3>> triangles;
};

/// Builds the mesh on the model's mean shape. The cylinder's axis is vertical (y) through the
/// centre of the least-squares circle fitted to the points' (x, z); a point is unwrapped to
/// (ρ̄ θ, y), θ = atan2(x − x_c, z − z_c), ρ̄ the mean radius (so that both coordinates are mm).
/// Throws InputError for a model with fewer than 3 surface points or bad options.
FaceMesh BuildFaceMesh(const ShapeModel& model, const FaceMeshOptions& options = {});

/// Writes `path` atomically: header "i<TAB>j<TAB>k", then one triangle per line, 0-based
/// indices into the model's points (model.json's order). Throws InputError for an index out
/// of range or an unwritable destination.
void SaveFaceMesh(const FaceMesh& mesh, const ShapeModel& model, const std::filesystem::path& path);

/// Reads `path` (as written by SaveFaceMesh); throws InputError naming the file, line and
/// column of a wrong header, a wrong number of fields, an index that is not an integer in
/// [0, point_count) or a triangle with a repeated vertex.
FaceMesh ReadFaceMesh(const std::filesystem::path& path, const ShapeModel& model);

/// The mesh of a model folder: `dir`/mesh.tsv when present, else built from the model.
FaceMesh LoadFaceMesh(const std::filesystem::path& dir, const ShapeModel& model);

}  // namespace plavis::tracker
