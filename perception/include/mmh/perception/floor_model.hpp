#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "mmh/common/config.hpp"
#include "mmh/perception/hsi.hpp"

namespace mmh::perception {

/// One class of floor colour (§III.A): a Gaussian (mean, standard deviation) on each HSI channel.
/// A chromatic class tests hue, saturation and intensity; an achromatic one (grey concrete, whose
/// hue is noise) tests saturation and intensity only.
struct FloorClass {
  bool chromatic = false;
  double hue_mean_deg = 0.0, hue_sigma_deg = 0.0;  ///< chromatic classes only
  double sat_mean = 0.0, sat_sigma = 0.0;
  double int_mean = 0.0, int_sigma = 0.0;
  double weight = 0.0;  ///< share of the reference pixels in this class
};

struct FloorModelOptions {
  /// A pixel has a valid hue only above this saturation; below it is classified by intensity.
  double chroma_sat_min = 0.125;
  /// A pixel belongs to a class when each tested channel lies within k_sigma standard deviations.
  double k_sigma = 3.0;
  /// Lower bounds of the standard deviations (sensor noise and the bins' quantisation).
  double min_sigma_hue_deg = 4.0, min_sigma_sat = 0.03, min_sigma_int = 0.025;
  /// Histogram peaks holding less than this share of the reference pixels are not floor classes.
  double min_class_fraction = 0.03;
  int max_classes = 4;
  /// Weight of a new frame's histogram when the model adapts (0: never adapts).
  double adapt_rate = 0.2;
  /// The floor's light varies across the image and between adaptations (vignetting, lamps, the
  /// camera's exposure following the scene): the intensity band is widened by this share of the
  /// class's mean intensity on each side.
  double light_tolerance = 0.05;
  /// A glossy floor mirrors the ceiling's lights: a highlight adds white light w to the floor's
  /// colour, which keeps its hue and its chroma (intensity minus the least channel, S * I) and
  /// raises its intensity. A pixel is floor when taking away some white w in [0, glare_white]
  /// (relative intensity) leaves it in a class. 0: no glare tolerance. A grey or white object
  /// brighter than a grey floor by less than glare_white is then floor too (say so).
  double glare_white = 0.0;

  /// Empty when valid, else what is wrong.
  std::string validate() const;
};

/// The paper's HSI background model of the floor: a histogram of floor colour addressed by H, S
/// and I bins, learnt from an image area known to be free; its peaks become floor classes, each a
/// Gaussian per channel. The floor mask of a pixel is the AND of its binary hue, saturation and
/// intensity tests against some class. The decision is tabulated over RGB quantised to 5 bits per
/// channel (the table is rebuilt when the classes change), so classifying a pixel is one lookup.
class FloorModel {
 public:
  static constexpr int kFileVersion = 1;
  static constexpr int kHueBins = 64, kSatBins = 16, kIntBins = 64;

  explicit FloorModel(const FloorModelOptions& options = {});

  /// Replaces the model by the histogram of the pixels of `bgr` (CV_8UC3) inside `area` where
  /// `exclude` (CV_8U, same size, or empty) is zero, every `step`-th pixel each way. Returns the
  /// number of pixels used; with fewer than `min_pixels` the model is left unchanged. With a
  /// `core` (a part of the area that is surely floor, such as the robot's own lane), a peak is a
  /// floor class only when it also holds min_class_fraction of the core's pixels: an object at the
  /// side of the area is not learnt as floor, while the area's width still spans the floor's
  /// light fall-off across the image.
  int learn(const cv::Mat& bgr, const cv::Rect& area, const cv::Mat& exclude, int step = 1,
            int min_pixels = 200, const cv::Rect& core = cv::Rect());
  /// Blends the histogram of the same pixels into the model with weight adapt_rate.
  int adapt(const cv::Mat& bgr, const cv::Rect& area, const cv::Mat& exclude, int step = 1,
            int min_pixels = 200, const cv::Rect& core = cv::Rect());

  bool empty() const { return classes_.empty(); }
  const std::vector<FloorClass>& classes() const { return classes_; }
  const FloorModelOptions& options() const { return options_; }
  /// The class test on exact HSI values.
  bool isFloor(const Hsi& p) const;
  /// The decision table's RGB quantisation: kTableBits per channel.
  static constexpr int kTableBits = 5;
  static constexpr int kTableCells = 1 << (3 * kTableBits);
  /// The table cell of a BGR pixel.
  static unsigned cellOf(const uint8_t* bgr) {
    constexpr int s = 8 - kTableBits;
    return (static_cast<unsigned>(bgr[2] >> s) << (2 * kTableBits)) |
           (static_cast<unsigned>(bgr[1] >> s) << kTableBits) | static_cast<unsigned>(bgr[0] >> s);
  }
  /// kTableCells bytes indexed by cellOf(): 1 floor, 0 not.
  const uint8_t* table() const { return table_.data(); }
  bool isFloorBgr(const uint8_t* bgr) const { return table_[cellOf(bgr)] != 0; }
  /// Names the table's contents: a new value, unique in the process, each time the table is
  /// rebuilt (0: never built). A copy keeps it, since it has the same table.
  uint64_t revision() const { return revision_; }

  /// Saves the classes as YAML (version, options, classes); atomic. InputError on failure.
  void save(const std::string& path) const;
  /// Reads a saved model; InputError (file, key, problem) for a bad file or another version.
  static FloorModel load(const std::string& path);
  /// A model made of given classes (its histogram is sampled from them).
  static FloorModel fromClasses(const FloorModelOptions& options, std::vector<FloorClass> classes);

 private:
  int histogram(const cv::Mat& bgr, const cv::Rect& area, const cv::Mat& exclude, int step,
                std::vector<float>& hist) const;
  void extractClasses();
  void rebuildTable();
  void histogramFromClasses();

  FloorModelOptions options_;
  std::vector<float> hist_;  ///< kHueBins * kSatBins * kIntBins, normalised to sum 1
  std::vector<float> core_;  ///< the same for the core of the area (empty: no core)
  std::vector<float> scratch_, scratch_core_;
  std::vector<FloorClass> classes_;
  std::vector<uint8_t> table_;
  uint64_t revision_ = 0;
};

FloorModelOptions loadFloorModelOptions(const ConfigNode& node);

}  // namespace mmh::perception
