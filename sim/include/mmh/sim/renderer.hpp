#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "mmh/common/camera_model.hpp"
#include "mmh/sim/world.hpp"

namespace mmh::sim {

/// What the simulated camera does besides the pinhole (each off at its neutral value).
struct RenderEffects {
  int supersampling = 1;          ///< subsamples per pixel side at surface edges (1: off)
  double vignetting = 0.0;        ///< relative light lost at the image corners (r^2 fall-off)
  bool soft_shadows = false;      ///< contact shadows on the floor at the feet of solids
  double shadow_length_m = 0.06;  ///< how far a contact shadow reaches (e-folding), m
  double shadow_depth = 0.45;     ///< light lost at the foot of a solid
  int max_subframes = 4;          ///< motion blur: at most this many renders per exposure
  /// The sensor's response curve on the final bytes: out = 255 (in / 255)^(1 / gamma) (1: the
  /// bytes as shaded; above 1 brightens the mid-tones, as a camera's gamma encoding does).
  double response_gamma = 1.0;
  /// Ray-cast every pixel on its own (the slow reference the fast floor is tested against).
  bool reference = false;
};

/// One frame to render.
struct RenderRequest {
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  ///< optical frame at exposure end
  /// The pose at the exposure's start: with it, the frame is the mean of sub-frames along the
  /// motion (one per pixel of image motion, up to max_subframes). Without it, a still.
  std::optional<Eigen::Isometry3d> X_WC_start;
  CameraIntrinsics k;
  double gain = 1.0;  ///< light times exposure on every surface
  double noise_sigma = 0.0;
  uint64_t seed = 1, frame_index = 0;
  Eigen::Vector2d p_W_pivot{0, 0};  ///< the tilted floor pivots about this point (below the robot)
  /// A rolling shutter: bands of rows, top to bottom, each exposed at its own time (its own
  /// poses; X_WC and X_WC_start above are then unused). Empty: a global shutter.
  struct RowBand {
    int v_end = 0;  ///< the band's rows run from the previous band's v_end to this one
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
    std::optional<Eigen::Isometry3d> X_WC_start;
  };
  std::vector<RowBand> bands;
  /// Boxes fixed to the camera, each a Workpiece whose X_WP is its pose in the optical frame C
  /// (X_CP): the gripper's fingers the camera looks past. Drawn at every sub-frame's and band's
  /// own pose, so that they stand still in the image while the world blurs past.
  std::vector<Workpiece> attached_C;
};

/// Ray-casts the camera's view of the world: one ray per pixel through the (distorted) pinhole,
/// against the floor with its marks and dirt, boxes and cylinders; pixels on surface edges are
/// re-cast with subsamples. Deterministic: the static floor texture is a fixed tile of hashed cell
/// values, the sensor noise a window of a Gaussian table drawn from the seed, placed by (seed,
/// frame); nothing depends on thread scheduling.
class Renderer {
 public:
  /// `world` must outlive the renderer (it is read at every frame, not copied).
  explicit Renderer(const World& world, const RenderEffects& effects = {});
  ~Renderer();

  void render(const RenderRequest& request, cv::Mat& bgr);
  /// `render` in two halves, for drawing on another thread while the world moves on: `begin`
  /// takes all it needs from the world now (poses of the solids and workpieces, culled); `finish`
  /// draws the pixels and reads nothing the simulation changes. No other call may run between a
  /// `begin` and the end of its `finish` (they share the renderer's ray and noise tables).
  struct Job;
  struct JobDeleter {
    void operator()(Job* job) const;
  };
  using JobPtr = std::unique_ptr<Job, JobDeleter>;
  JobPtr begin(const RenderRequest& request);
  void finish(const Job& job, cv::Mat& bgr);
  /// The ideal camera: a still, no effects, gain = the world's illumination.
  void render(const Eigen::Isometry3d& X_WC, const CameraIntrinsics& k, double noise_sigma,
              uint64_t seed, uint64_t frame_index, cv::Mat& bgr);
  /// Renders taken for the last frame (1 for a still, more for a blurred one).
  int lastSubframes() const { return last_subframes_; }
  /// Pixels re-cast with subsamples in the last frame.
  int lastSupersampledPixels() const { return last_supersampled_; }
  const RenderEffects& effects() const { return effects_; }

  /// What each pixel's centre saw in the last frame (its last sub-frame), the ground truth for
  /// segmentation tests.
  /// kSelf: a box attached to the camera (RenderRequest::attached_C).
  enum Surface : uint8_t { kFloor = 0, kMark = 1, kDirt = 2, kSolid = 3, kBeyond = 4, kSelf = 5 };
  /// CV_8U image of Surface values.
  void surfaces(cv::Mat& out) const;

 private:
  struct Frame;
  void updateRays(const CameraIntrinsics& k);
  void prepare(const RenderRequest& r, const Eigen::Isometry3d& X_WC, Frame& f) const;
  void shadeRow(const Frame& f, int v, float* col, uint16_t* ids) const;
  void referenceRow(const Frame& f, int v, float* col, uint16_t* ids) const;
  void exposeRow(const Frame& f, int v, const float* col, uint8_t* out) const;
  /// Re-casts the edge pixels of rows [v_begin, v_end) with subsamples; their count.
  int supersampleEdges(const Frame& f, cv::Mat& bgr, int v_begin, int v_end) const;
  int subframesFor(const RenderRequest& r) const;

  const World& world_;
  RenderEffects effects_;
  CameraIntrinsics rays_for_;
  bool rays_valid_ = false;
  cv::Mat rays_;             ///< CV_32FC2: normalized undistorted coordinates (x, y) of each pixel
  cv::Mat ids_;              ///< CV_16U: the surface each pixel sees (edges are where it changes)
  cv::Mat rays_x_, rays_y_;  ///< the same as two planes, for loops the compiler vectorises
  cv::Mat response_lut_;     ///< 256 bytes: RenderEffects::response_gamma's curve (made once)
  std::vector<float> texture_;  ///< kTextureSide^2 floor cell values in [-1, 1]
  /// Unit Gaussian samples for one seed: kNoisePairs for intensity, then as many for colour.
  std::shared_ptr<const std::vector<float>> noise_;
  uint64_t noise_seed_ = 0;
  int last_subframes_ = 1, last_supersampled_ = 0;
  static std::shared_ptr<const std::vector<float>> noiseTable(uint64_t seed);
};

}  // namespace mmh::sim
