#include "svr/synthesis/nc_matcher.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "image_checks.h"

namespace svr::synthesis {
namespace {

constexpr int kOrientationBins = 8;  // signed orientation, 45 degrees each
// Pre-smoothing of the gradients, px: about the physical camera's blur (0.8-1 px).
constexpr double kGradientSigmaPx = 1.0;
constexpr int kScales = 2;
// Small against the gradient of an 8-bit step (1/255 per px), so flat areas stay near 0.
constexpr float kMagnitudeFloor = 1e-3F;
// Local contrast normalisation of the refinement images: the local mean and deviation are
// Gaussian-weighted over about a refinement patch (sigma 4 px), and the deviation is floored
// at 0.01 (2.5 grey levels of 255) so flat areas stay flat instead of amplifying noise.
constexpr double kLcnSigmaPx = 4.0;
constexpr double kLcnDeviationFloor = 0.01;
constexpr int kSubCells = 4;  // 2 x 2 spatial layout per scale
// A centred descriptor with a smaller norm is flat: it cannot be matched.
constexpr double kMinDescriptorNorm = 1e-9;

int CellCenter(int index, int cell_px) { return index * cell_px + cell_px / 2; }

// Bilinear-free sampling: the pooled maps are already smooth at the cell scale.
float SampleClamped(const cv::Mat& map, int x, int y) {
  x = std::clamp(x, 0, map.cols - 1);
  y = std::clamp(y, 0, map.rows - 1);
  return map.at<float>(y, x);
}

// Buffers of one image's descriptors (step 1) and refinement image (step 7). cv::Mat::create
// keeps a buffer of the same size and type, so a matcher reuses them from frame to frame.
struct ImageBuffers {
  cv::Mat f, gx, gy, magnitude, angle, local_mean, normalised, pooled_magnitude, padded, integral;
  std::array<cv::Mat, kOrientationBins> channels;
  cv::Mat mean, mean_sq, deviation, lcn, lcn_padded;
};

// Local contrast normalisation for the refinement: zero local mean, unit local deviation,
// padded by @p pad (reflected) so every refinement window fits.
const cv::Mat& LocalContrastNormalised(const cv::Mat& gray, int pad, ImageBuffers& b) {
  gray.convertTo(b.f, CV_32F, 1.0 / 255.0);
  cv::GaussianBlur(b.f, b.mean, cv::Size(), kLcnSigmaPx);
  cv::multiply(b.f, b.f, b.mean_sq);
  cv::GaussianBlur(b.mean_sq, b.mean_sq, cv::Size(), kLcnSigmaPx);
  // deviation = sqrt(max(E[f^2] - E[f]^2, 0)) + floor
  cv::multiply(b.mean, b.mean, b.deviation);
  cv::subtract(b.mean_sq, b.deviation, b.deviation);
  cv::max(b.deviation, 0.0, b.deviation);
  cv::sqrt(b.deviation, b.deviation);
  cv::add(b.deviation, kLcnDeviationFloor, b.deviation);
  cv::subtract(b.f, b.mean, b.lcn);
  cv::divide(b.lcn, b.deviation, b.lcn);
  cv::copyMakeBorder(b.lcn, b.lcn_padded, pad, pad, pad, pad, cv::BORDER_REFLECT101);
  return b.lcn_padded;
}

void ComputeDenseDescriptorsInto(const cv::Mat& gray, const NcConfig& config, ImageBuffers& b,
                                 DenseDescriptors& out);

void RequirePair(const cv::Mat& virtual_gray, const cv::Mat& real_gray) {
  const std::string where = "NcMatcher::Match";
  detail::RequireImage(virtual_gray, CV_8UC1, where, "virtual image");
  detail::RequireImage(real_gray, CV_8UC1, where, "real image");
  detail::RequireSameSize(real_gray, virtual_gray, where, "real image", "virtual image");
}

// Sub-pixel offset of a peak from three samples (parabola through them), in [-0.5, 0.5].
float ParabolaOffset(float left, float centre, float right) {
  const float denominator = left - 2 * centre + right;
  if (std::abs(denominator) < 1e-12F) return 0;
  return std::clamp(0.5F * (left - right) / denominator, -0.5F, 0.5F);
}

}  // namespace

void NcConfig::Validate() const {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("NcConfig: " + what);
  };
  if (cell_px < 4) fail("cell_px must be >= 4, got " + std::to_string(cell_px));
  if (consensus_radius < 1) {
    fail("consensus_radius must be >= 1, got " + std::to_string(consensus_radius));
  }
  if (!(deformation_weight >= 0 && deformation_weight <= 1)) {
    fail("deformation_weight must be in [0, 1], got " + std::to_string(deformation_weight));
  }
  if (!(min_cell_energy >= 0 && min_cell_energy < 1)) {
    fail("min_cell_energy must be in [0, 1), got " + std::to_string(min_cell_energy));
  }
  if (!(min_relative_score >= 0 && min_relative_score < 1)) {
    fail("min_relative_score must be in [0, 1), got " + std::to_string(min_relative_score));
  }
  if (refine_radius_px < 1) {
    fail("refine_radius_px must be >= 1, got " + std::to_string(refine_radius_px));
  }
  if (refine_patch_px < 2) fail("refine_patch_px must be >= 2, got " + std::to_string(refine_patch_px));
  if (!(min_peak_curvature >= 0)) {
    fail("min_peak_curvature must be >= 0, got " + std::to_string(min_peak_curvature));
  }
  if (max_refined < 1) fail("max_refined must be >= 1, got " + std::to_string(max_refined));
  if (!(min_refine_correlation >= -1 && min_refine_correlation <= 1)) {
    fail("min_refine_correlation must be in [-1, 1], got " +
         std::to_string(min_refine_correlation));
  }
  if (roi_margin_px < 0) fail("roi_margin_px must be >= 0, got " + std::to_string(roi_margin_px));
}

DenseDescriptors ComputeDenseDescriptors(const cv::Mat& gray, const NcConfig& config) {
  ImageBuffers buffers;
  DenseDescriptors out;
  ComputeDenseDescriptorsInto(gray, config, buffers, out);
  return out;
}

namespace {

// Step 1a: each pixel's gradient magnitude, divided by the local mean magnitude (invariant
// to the worlds' differences in exposure, gamma and texture contrast, to first order), soft-
// assigned to its two nearest orientation bins: one image per bin in b.channels; the raw
// magnitude stays in b.magnitude.
void OrientationChannels(const cv::Mat& gray, const NcConfig& config, ImageBuffers& b) {
  gray.convertTo(b.f, CV_32F, 1.0 / 255.0);
  cv::GaussianBlur(b.f, b.f, cv::Size(), kGradientSigmaPx);
  cv::Sobel(b.f, b.gx, CV_32F, 1, 0, 3, 1.0 / 8.0);
  cv::Sobel(b.f, b.gy, CV_32F, 0, 1, 3, 1.0 / 8.0);
  cv::cartToPolar(b.gx, b.gy, b.magnitude, b.angle);
  cv::blur(b.magnitude, b.local_mean, cv::Size(3 * config.cell_px, 3 * config.cell_px));
  cv::add(b.local_mean, kMagnitudeFloor, b.local_mean);
  cv::divide(b.magnitude, b.local_mean, b.normalised);
  for (auto& c : b.channels) {
    c.create(b.f.size(), CV_32F);
    c.setTo(0);
  }
  const float bins_per_rad = static_cast<float>(kOrientationBins / (2 * CV_PI));
  std::array<float*, kOrientationBins> rows{};
  for (int y = 0; y < b.f.rows; ++y) {
    for (int bin = 0; bin < kOrientationBins; ++bin) rows[static_cast<std::size_t>(bin)] = b.channels[static_cast<std::size_t>(bin)].ptr<float>(y);
    const auto* m = b.normalised.ptr<float>(y);
    const auto* a = b.angle.ptr<float>(y);
    for (int x = 0; x < b.f.cols; ++x) {
      const float position = a[x] * bins_per_rad;
      const int whole = static_cast<int>(position);
      const float upper_weight = position - static_cast<float>(whole);
      rows[static_cast<std::size_t>(whole % kOrientationBins)][x] += m[x] * (1 - upper_weight);
      rows[static_cast<std::size_t>((whole + 1) % kOrientationBins)][x] += m[x] * upper_weight;
    }
  }
}

// Step 1b: each cell's gradient energy (the raw magnitude pooled over the cell at its centre),
// to leave out cells flatter than min_cell_energy times the mean.
std::vector<float> CellEnergies(const NcConfig& config, const DenseDescriptors& out, ImageBuffers& b) {
  cv::blur(b.magnitude, b.pooled_magnitude, cv::Size(config.cell_px, config.cell_px));
  std::vector<float> energy(static_cast<std::size_t>(out.rows * out.cols), 0.0F);
  for (int row = 0; row < out.rows; ++row) {
    for (int col = 0; col < out.cols; ++col) {
      energy[static_cast<std::size_t>(row * out.cols + col)] =
          SampleClamped(b.pooled_magnitude, CellCenter(col, config.cell_px), CellCenter(row, config.cell_px));
    }
  }
  return energy;
}

// Step 1c: two scales of the same histograms: 2 x 2 sub-cells of one cell each, and of two
// cells each (context for repetitive texture such as dashed lines and facades). Each sub-cell
// is the box mean cv::blur would give at its centre (window [x - k/2, x - k/2 + k), reflected
// at the border), read from an integral image: 16 full-image blurs cost more than the rest of
// the descriptors, and only 4 samples per cell and scale are used.
void PoolSubCells(const NcConfig& config, ImageBuffers& b, DenseDescriptors& out) {
  const int pad = config.cell_px * kScales;
  for (int bin = 0; bin < kOrientationBins; ++bin) {
    cv::copyMakeBorder(b.channels[static_cast<std::size_t>(bin)], b.padded, pad, pad, pad, pad,
                       cv::BORDER_REFLECT101);
    cv::integral(b.padded, b.integral, CV_64F);
    for (int scale = 0; scale < kScales; ++scale) {
      const int pool_px = config.cell_px * (scale + 1);
      const int half = pool_px / 2;
      const double inverse_area = 1.0 / (pool_px * pool_px);
      // Box mean over pixels [x - half, x - half + pool_px) x [y - half, ...) of the image.
      const auto box_mean = [&](int x, int y) {
        x = std::clamp(x, 0, b.f.cols - 1) + pad - half;
        y = std::clamp(y, 0, b.f.rows - 1) + pad - half;
        const double* top = b.integral.ptr<double>(y);
        const double* bottom = b.integral.ptr<double>(y + pool_px);
        return static_cast<float>(
            (bottom[x + pool_px] - bottom[x] - top[x + pool_px] + top[x]) * inverse_area);
      };
      for (int row = 0; row < out.rows; ++row) {
        for (int col = 0; col < out.cols; ++col) {
          const int cx = CellCenter(col, config.cell_px);
          const int cy = CellCenter(row, config.cell_px);
          auto* d = out.values.ptr<float>(row * out.cols + col) + scale * kSubCells * kOrientationBins;
          int k = 0;
          for (int sy : {-half, half}) {
            for (int sx : {-half, half}) d[(k++) * kOrientationBins + bin] = box_mean(cx + sx, cy + sy);
          }
        }
      }
    }
  }
}

// Step 1d: square roots (as RootSIFT) keep one strong edge from dominating; centring makes
// unrelated histograms correlate near 0 rather than near their common mean; unit norm. Cells
// flatter than min_cell_energy times the mean energy, or flat after centring, are invalid.
void NormaliseDescriptors(const NcConfig& config, const std::vector<float>& energy, DenseDescriptors& out) {
  const int cells = out.rows * out.cols;
  const int dims = out.values.cols;
  double mean_energy = 0;
  for (float e : energy) mean_energy += e;
  mean_energy /= cells;
  for (int cell = 0; cell < cells; ++cell) {
    float* d = out.values.ptr<float>(cell);
    if (energy[static_cast<std::size_t>(cell)] < config.min_cell_energy * mean_energy) {
      std::fill(d, d + dims, 0.0F);
      continue;
    }
    double sum = 0;
    for (int i = 0; i < dims; ++i) {
      d[i] = std::sqrt(d[i]);
      sum += d[i];
    }
    const auto mean = static_cast<float>(sum / dims);
    double norm_sq = 0;
    for (int i = 0; i < dims; ++i) {
      d[i] -= mean;
      norm_sq += static_cast<double>(d[i]) * d[i];
    }
    const double norm = std::sqrt(norm_sq);
    if (norm < kMinDescriptorNorm) {
      std::fill(d, d + dims, 0.0F);
      continue;
    }
    const auto inverse = static_cast<float>(1.0 / norm);
    for (int i = 0; i < dims; ++i) d[i] *= inverse;
    out.valid[static_cast<std::size_t>(cell)] = true;
  }
}

void ComputeDenseDescriptorsInto(const cv::Mat& gray, const NcConfig& config, ImageBuffers& b,
                                 DenseDescriptors& out) {
  const std::string where = "ComputeDenseDescriptors";
  detail::RequireImage(gray, CV_8UC1, where, "image");
  out.rows = gray.rows / config.cell_px;
  out.cols = gray.cols / config.cell_px;
  if (out.rows < 2 || out.cols < 2) {
    throw std::invalid_argument(where + ": a " + std::to_string(gray.cols) + "x" +
                                std::to_string(gray.rows) + " image has fewer than 2 x 2 cells of " +
                                std::to_string(config.cell_px) + " px");
  }
  const int cells = out.rows * out.cols;
  out.values.create(cells, kScales * kSubCells * kOrientationBins, CV_32F);
  out.values.setTo(0);
  out.valid.assign(static_cast<std::size_t>(cells), false);
  OrientationChannels(gray, config, b);
  const std::vector<float> energy = CellEnergies(config, out, b);
  PoolSubCells(config, b, out);
  NormaliseDescriptors(config, energy, out);
}

}  // namespace

DenseDescriptors CropDescriptors(const DenseDescriptors& d, const CellWindow& window) {
  const int row0 = std::clamp(window.row0, 0, d.rows);
  const int col0 = std::clamp(window.col0, 0, d.cols);
  const int row1 = std::clamp(window.row0 + window.rows, row0, d.rows);
  const int col1 = std::clamp(window.col0 + window.cols, col0, d.cols);
  DenseDescriptors out;
  out.rows = row1 - row0;
  out.cols = col1 - col0;
  out.values.create(out.rows * out.cols, d.values.cols, CV_32F);
  out.valid.resize(static_cast<std::size_t>(out.rows * out.cols));
  for (int row = 0; row < out.rows; ++row) {
    for (int col = 0; col < out.cols; ++col) {
      const int from = (row0 + row) * d.cols + col0 + col;
      const int to = row * out.cols + col;
      d.values.row(from).copyTo(out.values.row(to));
      out.valid[static_cast<std::size_t>(to)] = d.valid[static_cast<std::size_t>(from)];
    }
  }
  return out;
}

RoiWindows WindowsForRoi(const MotionRoi& roi, int rows, int cols, const NcConfig& config) {
  float x0 = roi.corners[0].x;
  float x1 = x0;
  float y0 = roi.corners[0].y;
  float y1 = y0;
  for (const cv::Point2f& c : roi.corners) {
    x0 = std::min(x0, c.x);
    x1 = std::max(x1, c.x);
    y0 = std::min(y0, c.y);
    y1 = std::max(y1, c.y);
  }
  // Cells whose centre (index * cell + cell / 2) lies in [lo - grow, hi + grow], clipped.
  const auto window = [&](float lo, float hi, float grow, int cells, int& first, int& count) {
    const float half = static_cast<float>(config.cell_px / 2);
    const auto cell = static_cast<float>(config.cell_px);
    first = std::clamp(static_cast<int>(std::ceil((lo - grow - half) / cell)), 0, cells);
    const int last = std::clamp(static_cast<int>(std::floor((hi + grow - half) / cell)), -1, cells - 1);
    count = std::max(0, last - first + 1);
  };
  RoiWindows w;
  const auto support = static_cast<float>(config.consensus_radius * config.cell_px);
  window(x0, x1, support, cols, w.real_cells.col0, w.real_cells.cols);
  window(y0, y1, support, rows, w.real_cells.row0, w.real_cells.rows);
  const float reach = support + static_cast<float>(config.roi_margin_px);
  window(x0, x1, reach, cols, w.virtual_cells.col0, w.virtual_cells.cols);
  window(y0, y1, reach, rows, w.virtual_cells.row0, w.virtual_cells.rows);
  return w;
}

Correlation4D Correlate(const DenseDescriptors& a, const DenseDescriptors& b) {
  Correlation4D c;
  Correlate(a, b, c);
  return c;
}

void Correlate(const DenseDescriptors& a, const DenseDescriptors& b, Correlation4D& c) {
  if (a.values.cols != b.values.cols || a.values.type() != CV_32F ||
      b.values.type() != CV_32F) {
    throw std::invalid_argument("Correlate: descriptor lengths differ (" +
                                std::to_string(a.values.cols) + " vs " +
                                std::to_string(b.values.cols) + ") or are not CV_32F");
  }
  c.a_rows = a.rows;
  c.a_cols = a.cols;
  c.b_rows = b.rows;
  c.b_cols = b.cols;
  c.values.resize(static_cast<std::size_t>(c.ACells()) * c.BCells());
  // Eigen's GEMM is ~10x faster than cv::gemm here (one core, no BLAS in OpenCV's build).
  using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const cv::Mat fa = a.values.isContinuous() ? a.values : a.values.clone();
  const cv::Mat fb = b.values.isContinuous() ? b.values : b.values.clone();
  const Eigen::Map<const RowMajor> A(fa.ptr<float>(), fa.rows, fa.cols);
  const Eigen::Map<const RowMajor> B(fb.ptr<float>(), fb.rows, fb.cols);
  Eigen::Map<RowMajor> C(c.values.data(), c.ACells(), c.BCells());
  C.noalias() = A * B.transpose();
  for (float& v : c.values) v = std::max(v, 0.0F);
}

void SoftMutualNearestNeighbour(Correlation4D& c) {
  const int na = c.ACells();
  const int nb = c.BCells();
  std::vector<float> max_over_b(static_cast<std::size_t>(na), 0.0F);
  std::vector<float> max_over_a(static_cast<std::size_t>(nb), 0.0F);
  for (int a = 0; a < na; ++a) {
    const float* row = &c.values[static_cast<std::size_t>(a) * nb];
    for (int b = 0; b < nb; ++b) {
      max_over_b[static_cast<std::size_t>(a)] = std::max(max_over_b[static_cast<std::size_t>(a)], row[b]);
      max_over_a[static_cast<std::size_t>(b)] = std::max(max_over_a[static_cast<std::size_t>(b)], row[b]);
    }
  }
  for (int a = 0; a < na; ++a) {
    float* row = &c.values[static_cast<std::size_t>(a) * nb];
    const float ma = max_over_b[static_cast<std::size_t>(a)];
    for (int b = 0; b < nb; ++b) {
      const float mb = max_over_a[static_cast<std::size_t>(b)];
      row[b] = (ma > 0 && mb > 0) ? row[b] * (row[b] / ma) * (row[b] / mb) : 0.0F;
    }
  }
}

Correlation4D NeighbourhoodConsensus(const Correlation4D& c, int radius,
                                     float deformation_weight) {
  Correlation4D out;
  NeighbourhoodConsensus(c, radius, deformation_weight, out);
  return out;
}

void NeighbourhoodConsensus(const Correlation4D& c, int radius, float deformation_weight,
                            Correlation4D& out) {
  if (&out == &c) {
    throw std::invalid_argument("NeighbourhoodConsensus: out must not be the input");
  }
  if (radius < 1) {
    throw std::invalid_argument("NeighbourhoodConsensus: radius must be >= 1, got " +
                                std::to_string(radius));
  }
  // The kernel K(da, db) over offsets da (in A) and db (in B), each in [-r, r]^2: 1 where the
  // offsets agree (the neighbours moved together), deformation_weight where they differ by
  // one cell, 0 otherwise. K(da, db) = K(db, da), so the filter is symmetric in A and B.
  struct Tap {
    int day, dax, dby, dbx;
    float weight;
  };
  std::vector<Tap> taps;
  for (int day = -radius; day <= radius; ++day) {
    for (int dax = -radius; dax <= radius; ++dax) {
      for (int dby = -radius; dby <= radius; ++dby) {
        for (int dbx = -radius; dbx <= radius; ++dbx) {
          const int difference = std::max(std::abs(dby - day), std::abs(dbx - dax));
          const float w = difference == 0 ? 1.0F : (difference == 1 ? deformation_weight : 0.0F);
          if (w > 0) taps.push_back({day, dax, dby, dbx, w});
        }
      }
    }
  }
  out.a_rows = c.a_rows;
  out.a_cols = c.a_cols;
  out.b_rows = c.b_rows;
  out.b_cols = c.b_cols;
  out.values.assign(c.values.size(), 0.0F);
  const int nb = c.BCells();
  for (int ay = 0; ay < c.a_rows; ++ay) {
    for (int ax = 0; ax < c.a_cols; ++ax) {
      float* target = &out.values[static_cast<std::size_t>(ay * c.a_cols + ax) * nb];
      for (const Tap& t : taps) {
        const int sy = ay + t.day;
        const int sx = ax + t.dax;
        if (sy < 0 || sy >= c.a_rows || sx < 0 || sx >= c.a_cols) continue;
        const float* source = &c.values[static_cast<std::size_t>(sy * c.a_cols + sx) * nb];
        // target(by, bx) += w * source(by + dby, bx + dbx) over the valid B range.
        const int by0 = std::max(0, -t.dby);
        const int by1 = std::min(c.b_rows, c.b_rows - t.dby);
        const int bx0 = std::max(0, -t.dbx);
        const int bx1 = std::min(c.b_cols, c.b_cols - t.dbx);
        for (int by = by0; by < by1; ++by) {
          float* dst = target + by * c.b_cols;
          const float* src = source + (by + t.dby) * c.b_cols + t.dbx;
          for (int bx = bx0; bx < bx1; ++bx) dst[bx] += t.weight * src[bx];
        }
      }
    }
  }
}

std::vector<CellMatch> ExtractMatchesBothWays(const Correlation4D& c) {
  const int na = c.ACells();
  const int nb = c.BCells();
  std::vector<int> best_b(static_cast<std::size_t>(na), -1);
  std::vector<float> best_b_score(static_cast<std::size_t>(na), 0.0F);
  std::vector<int> best_a(static_cast<std::size_t>(nb), -1);
  std::vector<float> best_a_score(static_cast<std::size_t>(nb), 0.0F);
  for (int a = 0; a < na; ++a) {
    const float* row = &c.values[static_cast<std::size_t>(a) * nb];
    for (int b = 0; b < nb; ++b) {
      if (row[b] > best_b_score[static_cast<std::size_t>(a)]) {
        best_b_score[static_cast<std::size_t>(a)] = row[b];
        best_b[static_cast<std::size_t>(a)] = b;
      }
      if (row[b] > best_a_score[static_cast<std::size_t>(b)]) {
        best_a_score[static_cast<std::size_t>(b)] = row[b];
        best_a[static_cast<std::size_t>(b)] = a;
      }
    }
  }
  std::vector<CellMatch> matches;
  for (int a = 0; a < na; ++a) {
    if (best_b[static_cast<std::size_t>(a)] >= 0) {
      matches.push_back({a, best_b[static_cast<std::size_t>(a)], best_b_score[static_cast<std::size_t>(a)]});
    }
  }
  for (int b = 0; b < nb; ++b) {
    const int a = best_a[static_cast<std::size_t>(b)];
    // Found from A already when it is mutual.
    if (a >= 0 && best_b[static_cast<std::size_t>(a)] != b) {
      matches.push_back({a, b, best_a_score[static_cast<std::size_t>(b)]});
    }
  }
  return matches;
}

struct NcMatcher::Workspace {
  ImageBuffers virtual_buffers;
  ImageBuffers real_buffers;
  DenseDescriptors a;
  DenseDescriptors b;
  Correlation4D correlation;
  Correlation4D filtered;
  cv::Mat response;
};

NcMatcher::NcMatcher(NcConfig config)
    : config_((config.Validate(), config)), workspace_(std::make_unique<Workspace>()) {}
NcMatcher::~NcMatcher() = default;
NcMatcher::NcMatcher(NcMatcher&&) noexcept = default;
NcMatcher& NcMatcher::operator=(NcMatcher&&) noexcept = default;

Correspondences NcMatcher::Match(const cv::Mat& virtual_gray, const cv::Mat& real_gray) {
  return MatchWindows(virtual_gray, real_gray, nullptr);
}

Correspondences NcMatcher::Match(const cv::Mat& virtual_gray, const cv::Mat& real_gray,
                                 const MotionRoi& real_roi) {
  return MatchWindows(virtual_gray, real_gray, &real_roi);
}

Correspondences NcMatcher::MatchWindows(const cv::Mat& virtual_gray, const cv::Mat& real_gray,
                                        const MotionRoi* roi) {
  RequirePair(virtual_gray, real_gray);
  Workspace& ws = *workspace_;
  ComputeDenseDescriptorsInto(virtual_gray, config_, ws.virtual_buffers, ws.a);
  ComputeDenseDescriptorsInto(real_gray, config_, ws.real_buffers, ws.b);
  const DenseDescriptors& a = ws.a;
  const DenseDescriptors& b = ws.b;
  CellWindow window_a{0, 0, a.rows, a.cols};
  CellWindow window_b{0, 0, b.rows, b.cols};
  DenseDescriptors a_window;
  DenseDescriptors b_window;
  if (roi != nullptr) {
    const RoiWindows w = WindowsForRoi(*roi, b.rows, b.cols, config_);
    if (w.virtual_cells.rows >= 2 && w.virtual_cells.cols >= 2 && w.real_cells.rows >= 2 &&
        w.real_cells.cols >= 2) {
      window_a = w.virtual_cells;
      window_b = w.real_cells;
      a_window = CropDescriptors(a, window_a);
      b_window = CropDescriptors(b, window_b);
    } else {
      roi = nullptr;  // the RoI barely touches the image: match the whole images
    }
  }
  const DenseDescriptors& a_used = roi != nullptr ? a_window : a;
  const DenseDescriptors& b_used = roi != nullptr ? b_window : b;
  Correlate(a_used, b_used, ws.correlation);
  SoftMutualNearestNeighbour(ws.correlation);
  NeighbourhoodConsensus(ws.correlation, config_.consensus_radius, config_.deformation_weight,
                         ws.filtered);
  SoftMutualNearestNeighbour(ws.filtered);
  std::vector<CellMatch> cells = ExtractMatchesBothWays(ws.filtered);

  const auto centre = [&](int cell, int cols) {
    return cv::Point(CellCenter(cell % cols, config_.cell_px), CellCenter(cell / cols, config_.cell_px));
  };
  // Window cell indices to whole-grid ones.
  const auto to_grid = [](int cell, const CellWindow& w, int grid_cols) {
    return (w.row0 + cell / w.cols) * grid_cols + w.col0 + cell % w.cols;
  };
  for (CellMatch& m : cells) {
    m.a = to_grid(m.a, window_a, a.cols);
    m.b = to_grid(m.b, window_b, b.cols);
  }
  if (roi != nullptr) {
    // The window's border ring gave the consensus its support; the budget goes to the RoI.
    cells.erase(std::remove_if(cells.begin(), cells.end(),
                               [&](const CellMatch& m) {
                                 return !roi->Contains(cv::Point2f(centre(m.b, b.cols)));
                               }),
                cells.end());
  }

  float best = 0;
  for (const CellMatch& m : cells) best = std::max(best, m.score);
  const float min_score = config_.min_relative_score * best;
  cells.erase(std::remove_if(cells.begin(), cells.end(),
                             [&](const CellMatch& m) { return m.score < min_score || m.score <= 0; }),
              cells.end());
  std::sort(cells.begin(), cells.end(),
            [](const CellMatch& l, const CellMatch& r) { return l.score > r.score; });
  if (static_cast<int>(cells.size()) > config_.max_refined) {
    cells.resize(static_cast<std::size_t>(config_.max_refined));
  }

  Correspondences out;
  out.reserve(cells.size());
  if (!config_.refine) {
    for (const CellMatch& m : cells) {
      out.push_back({cv::Point2f(centre(m.a, a.cols)), cv::Point2f(centre(m.b, b.cols)), m.score});
    }
    return out;
  }
  // Step 7: the virtual patch around the A cell centre against the real image within
  // +- refine_radius_px of the B cell centre; both images padded so every window fits.
  const int patch = config_.refine_patch_px;
  const int radius = config_.refine_radius_px;
  const int pad = patch + radius;
  const cv::Mat& virtual_lcn = LocalContrastNormalised(virtual_gray, pad, ws.virtual_buffers);
  const cv::Mat& real_lcn = LocalContrastNormalised(real_gray, pad, ws.real_buffers);
  cv::Mat& response = ws.response;
  for (const CellMatch& m : cells) {
    const cv::Point pa = centre(m.a, a.cols);
    const cv::Point pb = centre(m.b, b.cols);
    const cv::Mat templ = virtual_lcn(cv::Rect(pa.x + pad - patch, pa.y + pad - patch,
                                               2 * patch + 1, 2 * patch + 1));
    const cv::Mat window = real_lcn(cv::Rect(pb.x + pad - pad, pb.y + pad - pad, 2 * pad + 1,
                                             2 * pad + 1));
    cv::matchTemplate(window, templ, response, cv::TM_CCOEFF_NORMED);
    double peak = 0;
    cv::Point at;
    cv::minMaxLoc(response, nullptr, &peak, nullptr, &at);
    // A peak on the window's edge may be the slope of one outside it: not a match.
    if (peak < config_.min_refine_correlation || at.x == 0 || at.y == 0 ||
        at.x == response.cols - 1 || at.y == response.rows - 1) {
      continue;
    }
    const auto r = [&](int dy, int dx) { return response.at<float>(at.y + dy, at.x + dx); };
    const float hxx = r(0, -1) - 2 * r(0, 0) + r(0, 1);
    const float hyy = r(-1, 0) - 2 * r(0, 0) + r(1, 0);
    const float hxy = (r(1, 1) - r(1, -1) - r(-1, 1) + r(-1, -1)) / 4;
    // Eigenvalues of [[hxx, hxy], [hxy, hyy]]; at a maximum both are negative.
    const float mean = (hxx + hyy) / 2;
    const float spread = std::sqrt(std::max(0.0F, (hxx - hyy) * (hxx - hyy) / 4 + hxy * hxy));
    if (mean + spread > -config_.min_peak_curvature) continue;
    const float dx = ParabolaOffset(response.at<float>(at.y, at.x - 1), response.at<float>(at.y, at.x),
                                    response.at<float>(at.y, at.x + 1));
    const float dy = ParabolaOffset(response.at<float>(at.y - 1, at.x), response.at<float>(at.y, at.x),
                                    response.at<float>(at.y + 1, at.x));
    const cv::Point2f refined(static_cast<float>(pb.x - radius + at.x) + dx,
                              static_cast<float>(pb.y - radius + at.y) + dy);
    out.push_back({cv::Point2f(pa), refined, m.score * static_cast<float>(peak)});
  }
  return out;
}

}  // namespace svr::synthesis
