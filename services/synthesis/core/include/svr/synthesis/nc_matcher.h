#pragma once

// A dense matcher with the structure of NC-Net (Rocco et al., "Neighbourhood Consensus
// Networks", NeurIPS 2018), which the paper uses for DVSN_r (Sec. IV-B), without learned
// weights (none can be downloaded here):
//
//  1. dense descriptors on a coarse grid (one per cell of NcConfig::cell_px), L2-normalised.
//     Instead of a CNN: multi-scale histograms of signed gradient orientation, with gradient
//     magnitudes normalised by their local mean, so that exposure, gamma, texture contrast
//     and lighting differences between the twin and the physical world change them little;
//  2. the full 4-D correlation c(i, j, k, l) = <f_A(i, j), f_B(k, l)> over all cell pairs,
//     clamped at 0 (NC-Net's features are non-negative after ReLU, so its correlations are);
//  3. soft mutual nearest-neighbour filtering: c * (c / max_A c) * (c / max_B c);
//  4. 4-D neighbourhood-consensus filtering: a fixed 4-D kernel that adds the correlation of
//     neighbouring cell pairs displaced consistently (the same offset in A and in B, +-1 cell
//     of local deformation), in place of NC-Net's learned 4-D convolutions; symmetric in A
//     and B, as NC-Net makes its filter;
//  5. soft mutual nearest-neighbour filtering again;
//  6. matches extracted in both directions (A -> B and B -> A argmax), with their scores;
//  7. (not in NC-Net, which is coarse) each match is refined to sub-pixel accuracy by
//     normalised cross-correlation of a patch of the local-contrast-normalised images within
//     +- NcConfig::refine_radius_px, since a cell of 10 px is too coarse for compositing.
//
// A is the virtual image, B the real one.
//
// With a region of interest of the real image (the MAAF RoI, motion_filter.h) steps 2-7 run
// on windows of the grids only: the B cells around the RoI and the A cells within
// NcConfig::roi_margin_px of them (where their partners can be), and the refinement budget
// goes to matches whose real cell is inside the RoI. The mutual-nearest-neighbour steps then
// compare a real cell with every virtual cell it can plausibly match, so they keep their
// meaning; the 4-D tensor is ~2x smaller for the default RoI (45 % of the image).

#include <cstddef>
#include <memory>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "svr/synthesis/motion_filter.h"

#include "svr/synthesis/correspondence.h"

namespace svr::synthesis {

struct NcConfig {
  int cell_px = 10;  ///< >= 4: grid cell (stride) of the coarse descriptors, px
  /// Cells of the 4-D consensus neighbourhood on each side (1 = a 3 x 3 x 3 x 3 kernel), >= 1.
  int consensus_radius = 1;
  /// Weight of neighbour pairs whose displacement differs by one cell (local deformation)
  /// relative to consistently displaced ones, in [0, 1].
  float deformation_weight = 0.25F;
  /// Cells whose gradient energy is below this fraction of the image's mean carry no
  /// descriptor (sky, flat walls): their matches would be noise. In [0, 1).
  float min_cell_energy = 0.1F;
  /// Matches whose filtered score is below this fraction of the image's best score are
  /// dropped, in [0, 1).
  float min_relative_score = 0.05F;
  bool refine = true;         ///< sub-pixel refinement (step 7)
  int refine_radius_px = 6;   ///< >= 1: search radius of the refinement, px
  int refine_patch_px = 6;    ///< >= 2: half size of the refinement patch, px
  /// >= 1: only the best-scoring matches are refined (and kept), for a bounded frame time.
  int max_refined = 300;
  /// Refinements whose normalised cross-correlation peak is below this are dropped, [-1, 1].
  float min_refine_correlation = 0.5F;
  /// Refinements whose correlation peak is flatter than this in its flattest direction (the
  /// smaller magnitude of the Hessian's eigenvalues, per px^2) are dropped, >= 0: along an
  /// edge or a lane line the peak slides (the aperture problem), so its position is arbitrary.
  float min_peak_curvature = 0.05F;
  /// px, >= 0: with a RoI, the virtual cells searched reach this far beyond the real cells'
  /// window: the largest registration shift expected (colocation errors of a few cm and
  /// tenths of a degree shift the image by up to ~15 px at 320 x 240; 30 leaves a margin).
  int roi_margin_px = 30;

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

/// Dense L2-normalised descriptors on a grid of rows x cols cells (row-major), cell centres
/// at the pixels (col cell_px + cell_px / 2, row cell_px + cell_px / 2), integer division.
struct DenseDescriptors {
  int rows = 0;
  int cols = 0;
  cv::Mat values;            ///< CV_32F, rows * cols x dims; all-zero rows carry no descriptor
  std::vector<bool> valid;   ///< rows * cols
};

/// Step 1. @p gray is CV_8UC1 with at least 2 cells each way.
/// @throws std::invalid_argument for an empty image, another type, or too small an image.
DenseDescriptors ComputeDenseDescriptors(const cv::Mat& gray, const NcConfig& config);

/// The 4-D correlation c(a, b) of a = (i, j) in A and b = (k, l) in B, stored as a
/// (a_rows * a_cols) x (b_rows * b_cols) matrix, a and b row-major.
struct Correlation4D {
  int a_rows = 0, a_cols = 0, b_rows = 0, b_cols = 0;
  std::vector<float> values;
  float& at(int a, int b) { return values[static_cast<std::size_t>(a) * BCells() + b]; }
  float at(int a, int b) const { return values[static_cast<std::size_t>(a) * BCells() + b]; }
  int ACells() const { return a_rows * a_cols; }
  int BCells() const { return b_rows * b_cols; }
};

/// Step 2: correlation of two descriptor grids, clamped at 0, into @p out (its storage is
/// reused: a 2-D correlation of 768 cells is 2.4 MB, and fresh pages cost more than the GEMM).
/// @throws std::invalid_argument if the descriptor lengths differ.
void Correlate(const DenseDescriptors& a, const DenseDescriptors& b, Correlation4D& out);
Correlation4D Correlate(const DenseDescriptors& a, const DenseDescriptors& b);

/// Step 3 / 5, in place: c <- c * (c / max over A) * (c / max over B) (0 where a max is 0).
void SoftMutualNearestNeighbour(Correlation4D& correlation);

/// Step 4: the 4-D consensus filter (see the file comment) into @p out (storage reused;
/// must not be @p correlation).
/// @throws std::invalid_argument for radius < 1 or out aliasing correlation.
void NeighbourhoodConsensus(const Correlation4D& correlation, int radius,
                            float deformation_weight, Correlation4D& out);
Correlation4D NeighbourhoodConsensus(const Correlation4D& correlation, int radius,
                                     float deformation_weight);

/// One cell match of step 6.
struct CellMatch {
  int a = 0;  ///< cell index in A
  int b = 0;  ///< cell index in B
  float score = 0;
};

/// Step 6: the best B cell of every A cell and the best A cell of every B cell with a score
/// > 0, without duplicates (a pair found both ways is listed once).
std::vector<CellMatch> ExtractMatchesBothWays(const Correlation4D& correlation);

/// A rectangle of grid cells: rows [row0, row0 + rows), cols [col0, col0 + cols).
struct CellWindow {
  int row0 = 0, col0 = 0, rows = 0, cols = 0;
};

/// The cells of @p d inside @p window (clipped to the grid), as a grid of their own.
DenseDescriptors CropDescriptors(const DenseDescriptors& d, const CellWindow& window);

/// The windows steps 2-7 use for @p roi on grids of @p rows x @p cols cells of @p cell_px:
/// B = the cells whose centre is within consensus_radius cells of the RoI's bounding box,
/// A = B grown by roi_margin_px (both clipped to the grid).
struct RoiWindows {
  CellWindow virtual_cells;  ///< A
  CellWindow real_cells;     ///< B
};
RoiWindows WindowsForRoi(const MotionRoi& roi, int rows, int cols, const NcConfig& config);

/// Not thread-safe: Match reuses the instance's buffers (correlation, descriptor and
/// refinement images: fresh pages cost more than the arithmetic here), hence not const. One
/// per thread.
class NcMatcher {
 public:
  /// @throws std::invalid_argument if config.Validate() does.
  explicit NcMatcher(NcConfig config);
  ~NcMatcher();
  NcMatcher(NcMatcher&&) noexcept;
  NcMatcher& operator=(NcMatcher&&) noexcept;

  /// Steps 1-7 on two CV_8UC1 images of the same size, over the whole images.
  /// @throws std::invalid_argument for empty, differently sized or non-CV_8UC1 images.
  Correspondences Match(const cv::Mat& virtual_gray, const cv::Mat& real_gray);
  /// Steps 1-7 with the match budget spent inside @p real_roi (see the file comment): every
  /// returned match has its real cell inside the RoI (its refined point may lie up to
  /// refine_radius_px outside). Falls back to the whole images if the windows have fewer
  /// than 2 x 2 cells.
  /// @throws std::invalid_argument as Match.
  Correspondences Match(const cv::Mat& virtual_gray, const cv::Mat& real_gray,
                        const MotionRoi& real_roi);
  const NcConfig& config() const { return config_; }

 private:
  struct Workspace;
  Correspondences MatchWindows(const cv::Mat& virtual_gray, const cv::Mat& real_gray,
                               const MotionRoi* real_roi);

  NcConfig config_;
  std::unique_ptr<Workspace> workspace_;
};

}  // namespace svr::synthesis
