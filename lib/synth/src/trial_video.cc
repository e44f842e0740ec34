#include "stemcut/synth/trial_video.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "stemcut/core/atomic_file.h"
#include "stemcut/core/error.h"
#include "stemcut/core/random.h"
#include "stemcut/plot/png.h"
#include "stemcut/video/sequence.h"

namespace stemcut::synth {
namespace {

constexpr double kGravityMmS2 = 9810.0;

// Adds a round Gaussian blob of `color` × `intensity` centred at (cx, cy).
void AddGlow(cv::Mat3f& image, double cx, double cy, double sigma, double intensity,
             const cv::Vec3f& color) {
  const int r = static_cast<int>(std::ceil(3.5 * sigma));
  for (int y = std::max(0, int(cy) - r); y <= std::min(image.rows - 1, int(cy) + r); ++y) {
    for (int x = std::max(0, int(cx) - r); x <= std::min(image.cols - 1, int(cx) + r); ++x) {
      const double d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
      image(y, x) += color * static_cast<float>(intensity * std::exp(-d2 / (2 * sigma * sigma)));
    }
  }
}

// Blends a soft disc of `color` with opacity `alpha` at its centre.
void BlendPuff(cv::Mat3f& image, double cx, double cy, double radius, double alpha,
               const cv::Vec3f& color) {
  const int r = static_cast<int>(std::ceil(radius));
  for (int y = std::max(0, int(cy) - r); y <= std::min(image.rows - 1, int(cy) + r); ++y) {
    for (int x = std::max(0, int(cx) - r); x <= std::min(image.cols - 1, int(cx) + r); ++x) {
      const double d2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (radius * radius);
      if (d2 >= 1.0) continue;
      const float a = static_cast<float>(alpha * (1.0 - d2) * (1.0 - d2));
      image(y, x) = image(y, x) * (1.0f - a) + color * a;
    }
  }
}

struct Puff {
  double born_s, drift_px_s, rise_px_s;
};

}  // namespace

bool TrialVideoOptions::Validate(std::string* error) const {
  auto fail = [&](const char* m) {
    *error = m;
    return false;
  };
  if (width < 64 || height < 64 || width % 2 || height % 2)
    return fail("frame size must be even and ≥ 64x64");
  if (!(fps >= 1.0 && fps <= 1000.0)) return fail("fps must be in [1, 1000]");
  if (!(duration_s > 0.0 && duration_s <= 600.0)) return fail("duration must be in (0, 600] s");
  if (!(laser_on_s >= 0.1)) return fail("laser_on must be ≥ 0.1 s (the baseline comes first)");
  if (pierce_time_s && !(*pierce_time_s > 0.0)) return fail("pierce time must be > 0");
  if (cut_time_s && !(*cut_time_s > 0.0)) return fail("cut time must be > 0");
  if (!(noise_sigma >= 0.0 && noise_sigma <= 50.0)) return fail("noise must be in [0, 50]");
  if (!(flicker >= 0.0 && flicker <= 0.5)) return fail("flicker must be in [0, 0.5]");
  if (!(shake_px >= 0.0 && shake_px <= 20.0)) return fail("shake must be in [0, 20] px");
  if (!(px_per_mm >= 0.0)) return fail("px_per_mm must be ≥ 0");
  return true;
}

// Where the frames go: a video file, or for a printf pattern
// (dir/frame_%05d.png) an image sequence: lossless PNG frames numbered from
// 1 and, for variable frame rates, a timestamps.csv beside them. The
// sequence is written into a scratch directory renamed into place at the
// end, so a failed run leaves nothing.
class FrameSink {
 public:
  FrameSink(const std::string& path, const video::WriterOptions& options, bool with_timestamps)
      : with_timestamps_(with_timestamps) {
    if (!video::IsImageSequencePath(path)) {
      video_.emplace(path, options);
      return;
    }
    namespace fs = std::filesystem;
    const fs::path pattern(path);
    dir_ = pattern.parent_path().empty() ? fs::path(".") : pattern.parent_path();
    name_ = pattern.filename().string();
    if (fs::path(name_).extension() != ".png")
      throw InputError(InFile(path), "image sequences are written as .png frames");
    std::error_code ec;
    if (fs::exists(dir_, ec) && !fs::is_empty(dir_, ec)) {
      throw InputError(InFile(dir_.string()), "the frames' directory exists and is not empty");
    }
    scratch_ = dir_.string() + ".tmp." + std::to_string(::getpid());
    fs::remove_all(scratch_, ec);
    fs::create_directories(scratch_);
  }
  ~FrameSink() {
    std::error_code ec;
    if (!scratch_.empty()) std::filesystem::remove_all(scratch_, ec);
  }
  void Write(const cv::Mat& bgr, double pts_s) {
    if (video_) return video_->Write(bgr, pts_s);
    const std::string file = video::FrameFileName(name_, ++frames_);
    // Plain writes: the whole scratch directory is renamed into place at the end.
    const std::string png = plot::EncodePngBgr(bgr.data, bgr.cols, bgr.rows, bgr.step, 1);
    std::ofstream out(std::filesystem::path(scratch_) / file, std::ios::binary);
    out.write(png.data(), static_cast<std::streamsize>(png.size()));
    if (!out)
      throw std::runtime_error("cannot write " + (std::filesystem::path(scratch_) / file).string());
    times_ += fmt::format("{:.9f}\n", pts_s);
  }
  void Close() {
    if (video_) return video_->Close();
    if (with_timestamps_)
      WriteFileAtomic((std::filesystem::path(scratch_) / "timestamps.csv").string(),
                      "time_s\n" + times_);
    std::error_code ec;
    std::filesystem::remove(dir_, ec);  // empty, if it exists
    std::filesystem::rename(scratch_, dir_);
    scratch_.clear();
  }

 private:
  std::optional<video::VideoWriter> video_;
  bool with_timestamps_ = false;
  std::filesystem::path dir_;
  std::string name_, scratch_, times_;
  int frames_ = 0;
};

VideoTruth WriteTrialVideo(const std::string& path, const TrialVideoOptions& o) {
  std::string error;
  if (!o.Validate(&error)) throw InputError(error);
  const double W = o.width, H = o.height;
  const double ppm = o.px_per_mm > 0 ? o.px_per_mm : H / 125.0;
  Random random(o.seed);

  // Event times.
  VideoTruth truth;
  truth.fps = o.fps;
  truth.vfr = o.vfr;
  truth.codec = video::IsImageSequencePath(path) ? "png" : video::ToString(o.codec);
  const double on = o.laser_on_s;
  std::optional<double> pierce, detach;
  if (o.pierce_time_s) pierce = on + *o.pierce_time_s;
  if (o.cut_time_s) detach = on + *o.cut_time_s;
  if (pierce && detach && *pierce >= *detach) pierce.reset();
  double off = on + o.max_on_time_s;
  if (detach)
    off = *detach + o.laser_off_after_s;
  else if (pierce)
    off = *pierce + o.laser_off_after_s;
  auto within = [&](std::optional<double> t) -> std::optional<double> {
    if (t && *t < o.duration_s - 1e-9) return t;
    return std::nullopt;
  };
  truth.laser_on_s = within(on);
  truth.pierce_s = within(pierce);
  truth.detach_s = within(detach);
  truth.laser_off_s = within(off);

  // Frame times.
  std::vector<double> times;
  for (double t = 0.0; t < o.duration_s - 1e-9;) {
    times.push_back(t);
    double step = 1.0 / o.fps;
    if (o.vfr) {
      step *= random.Uniform(0.75, 1.25);
      if (random.Uniform() < 0.04) step += 1.0 / o.fps;  // a dropped frame
    }
    t += step;
  }

  // Geometry.
  const double x_stem = 0.42 * W, y_clip = 0.08 * H, y_spot = 0.36 * H;
  const double fruit_cy = 0.66 * H, fruit_ax = 0.085 * H, fruit_ay = 0.115 * H;
  const double fruit_top = fruit_cy - fruit_ay;
  const double x_exit = x_stem + 0.14 * W;
  const int stem_px = std::max(2, static_cast<int>(std::lround(2.24 * ppm)));
  const cv::Vec3f stem_color(50, 130, 70), fruit_color(40, 35, 190), glow_color(255, 245, 230);
  const cv::Vec3f exit_color(235, 225, 255), smoke_color(205, 205, 210);

  // Backdrop: vertical gradient with faint texture, so the scene is not flat.
  cv::Mat3f backdrop(o.height, o.width);
  for (int y = 0; y < o.height; ++y) {
    for (int x = 0; x < o.width; ++x) {
      const float g =
          static_cast<float>(150.0 - 30.0 * y / H + 6.0 * std::sin(x * 0.21) * std::sin(y * 0.17));
      backdrop(y, x) = cv::Vec3f(g + 4, g, g - 3);
    }
  }
  for (int k = 0; k < 6; ++k) {  // marks on the backdrop
    const int x = static_cast<int>(random.Uniform(0.6, 0.98) * W);
    const int y = static_cast<int>(random.Uniform(0.05, 0.95) * H);
    cv::rectangle(backdrop, cv::Rect(x, y, 3 + k, 2 + k), cv::Scalar(110, 110, 115), cv::FILLED);
  }
  cv::rectangle(backdrop, cv::Rect(int(x_stem - 0.04 * H), 0, int(0.08 * H), int(y_clip)),
                cv::Scalar(60, 60, 70), cv::FILLED);

  std::vector<Puff> puffs;
  if (o.smoke) {
    for (double t = on + 0.08; t < o.duration_s; t += 1.0 / 15.0) {
      puffs.push_back({t, random.Uniform(-0.04, 0.04) * W, random.Uniform(0.25, 0.45) * H});
    }
  }
  const double flicker_phase = random.Uniform(0.0, 2 * std::numbers::pi);
  const double shake_phase[4] = {random.Uniform(0, 6.3), random.Uniform(0, 6.3),
                                 random.Uniform(0, 6.3), random.Uniform(0, 6.3)};

  video::WriterOptions writer_options;
  writer_options.codec = o.codec;
  writer_options.width = o.width;
  writer_options.height = o.height;
  writer_options.fps_nominal = o.fps;
  writer_options.quality = o.codec == video::VideoCodec::kH264 ? 23 : 5;
  writer_options.gop_frames = std::max(1, static_cast<int>(std::lround(2 * o.fps)));
  FrameSink writer(path, writer_options, o.vfr);
  cv::RNG noise_rng(o.seed * 7919 + 17);
  cv::Mat3f image;
  cv::Mat3f noise(o.height, o.width);
  cv::Mat frame;
  for (double t : times) {
    backdrop.copyTo(image);
    const double fall =
        detach && t > *detach ? 0.5 * kGravityMmS2 * ppm * (t - *detach) * (t - *detach) : 0.0;
    // Stem: above the spot fixed, below it falling with the fruit after detach.
    const double stem_gap = detach && t > *detach ? 0.01 * H : 0.0;
    cv::line(image, cv::Point2d(x_stem, y_clip), cv::Point2d(x_stem, y_spot - stem_gap),
             cv::Scalar(stem_color), stem_px);
    cv::line(image, cv::Point2d(x_stem, y_spot + stem_gap + fall),
             cv::Point2d(x_stem, fruit_top + 2 + fall), cv::Scalar(stem_color), stem_px);
    // Fruit with a highlight and a calyx.
    const cv::Point2d fruit_c(x_stem, fruit_cy + fall);
    cv::ellipse(image, cv::RotatedRect(fruit_c, cv::Size2f(2 * fruit_ax, 2 * fruit_ay), 0),
                cv::Scalar(fruit_color), cv::FILLED, cv::LINE_AA);
    cv::ellipse(image,
                cv::RotatedRect(fruit_c + cv::Point2d(-0.3 * fruit_ax, -0.3 * fruit_ay),
                                cv::Size2f(0.5 * fruit_ax, 0.6 * fruit_ay), 20),
                cv::Scalar(70, 80, 225), cv::FILLED, cv::LINE_AA);
    cv::ellipse(image,
                cv::RotatedRect(cv::Point2d(x_stem, fruit_top + 0.1 * fruit_ay + fall),
                                cv::Size2f(1.2 * fruit_ax, 0.25 * fruit_ay), 0),
                cv::Scalar(40, 140, 60), cv::FILLED, cv::LINE_AA);
    // Guide dot.
    BlendPuff(image, x_stem, y_spot, std::max(1.5, 0.012 * H), 0.6, cv::Vec3f(70, 60, 230));
    // Smoke.
    for (const Puff& p : puffs) {
      const double age = t - p.born_s;
      if (age <= 0 || t > off + 0.6) continue;
      BlendPuff(image, x_stem + p.drift_px_s * age, y_spot - p.rise_px_s * age,
                0.03 * H + 0.12 * H * age, 0.3 * std::exp(-age / 0.6), smoke_color);
    }
    // Glow at the spot, and the exit spot after pierce.
    double glow = 0.0;
    if (t >= on && t < off)
      glow = std::min(1.0, 0.6 + 0.4 * (t - on) / 0.004) * (1.0 + 0.05 * random.Normal());
    else if (t >= off)
      glow = 0.25 * std::exp(-(t - off) / 0.04);
    if (glow > 0.0) AddGlow(image, x_stem, y_spot, 0.018 * H, 230.0 * glow, glow_color / 255.0f);
    if (pierce && t >= *pierce && t < off) {
      const double r = std::min(0.035 * H, std::max(1.5, 0.008 * H) + 0.1 * H * (t - *pierce));
      BlendPuff(image, x_exit, y_spot, r + 1.0, 1.0, exit_color);
      AddGlow(image, x_exit, y_spot, r, 60.0, glow_color / 255.0f);
    }
    // Whole-frame gain: mains flicker and the auto-exposure dip.
    double gain =
        1.0 + o.flicker * std::sin(2 * std::numbers::pi * o.flicker_hz * t + flicker_phase);
    if (o.exposure_dip && t > on + 0.03 && t < on + 0.18) {
      gain *= 1.0 - 0.25 * std::sin(std::numbers::pi * (t - on - 0.03) / 0.15);
    }
    image *= gain;
    if (o.shake_px > 0.0) {
      const double dx = o.shake_px * (0.6 * std::sin(37.0 * t + shake_phase[0]) +
                                      0.4 * std::sin(91.0 * t + shake_phase[1]));
      const double dy = o.shake_px * (0.6 * std::sin(43.0 * t + shake_phase[2]) +
                                      0.4 * std::sin(83.0 * t + shake_phase[3]));
      const cv::Matx23d shift(1, 0, dx, 0, 1, dy);
      cv::warpAffine(image, image, shift, image.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    }
    if (o.noise_sigma > 0.0) {
      noise_rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(o.noise_sigma));
      image += noise;
    }
    image.convertTo(frame, CV_8UC3);  // saturating
    writer.Write(frame, t);
  }
  writer.Close();
  std::string what = truth.codec + (o.vfr ? " VFR " : " CFR ") +
                     std::to_string(static_cast<int>(std::lround(o.fps))) + " fps";
  if (o.cut_time_s)
    what += ", cut trial";
  else if (!o.pierce_time_s)
    what += ", no pierce";
  else
    what += ", pierce trial";
  if (o.noise_sigma > 3) what += ", noise";
  if (o.flicker > 0) what += ", flicker";
  if (o.shake_px > 0) what += ", shake";
  if (o.smoke) what += ", smoke";
  if (o.exposure_dip) what += ", exposure dip";
  truth.description = what;
  return truth;
}

std::vector<SuiteEntry> StandardSuite(uint64_t seed) {
  std::vector<SuiteEntry> suite;
  auto add = [&](std::string name, TrialVideoOptions o) {
    o.seed = seed * 1000 + suite.size() + 1;
    suite.push_back({std::move(name), o});
  };
  const struct {
    double fps;
    bool vfr;
    video::VideoCodec codec;
  } streams[] = {{30, false, video::VideoCodec::kH264},  {60, false, video::VideoCodec::kH264},
                 {120, false, video::VideoCodec::kH264}, {30, true, video::VideoCodec::kH264},
                 {60, true, video::VideoCodec::kH264},   {30, false, video::VideoCodec::kMjpeg},
                 {120, true, video::VideoCodec::kMjpeg}, {240, false, video::VideoCodec::kH264}};
  int k = 0;
  for (const auto& s : streams) {
    const std::string stream = std::to_string(static_cast<int>(s.fps)) + (s.vfr ? "vfr" : "cfr") +
                               "_" + video::ToString(s.codec);
    const std::string ext = s.codec == video::VideoCodec::kH264 ? ".mp4" : ".mkv";
    TrialVideoOptions base;
    base.fps = s.fps;
    base.vfr = s.vfr;
    base.codec = s.codec;
    base.duration_s = s.fps >= 120 ? 1.6 : 2.0;
    base.laser_on_s = 0.3013 + 0.037 * k;  // off the frame grid
    // A clean pierce trial, a difficult one, a cut trial.
    TrialVideoOptions pierce = base;
    pierce.pierce_time_s = 0.45 + 0.05 * k;
    add(stream + "_pierce" + ext, pierce);
    TrialVideoOptions hard = base;
    hard.pierce_time_s = 0.5 + 0.03 * k;
    hard.noise_sigma = 4.0;
    hard.flicker = 0.06;
    hard.flicker_hz = k % 2 ? 120.0 : 100.0;
    hard.shake_px = 2.0;
    hard.smoke = true;
    hard.exposure_dip = true;
    add(stream + "_hard" + ext, hard);
    TrialVideoOptions cut = base;
    cut.pierce_time_s = 0.3 + 0.02 * k;
    cut.cut_time_s = 0.7 + 0.04 * k;
    cut.laser_off_after_s = 0.05;
    cut.smoke = k % 2 == 0;
    cut.shake_px = k % 3 == 0 ? 1.5 : 0.0;
    cut.exposure_dip = k % 2 == 1;
    add(stream + "_cut" + ext, cut);
    ++k;
  }
  TrialVideoOptions none;
  none.pierce_time_s.reset();
  none.max_on_time_s = 0.9;
  none.laser_on_s = 0.4123;
  none.smoke = true;
  add("30cfr_h264_nopierce.mp4", none);
  TrialVideoOptions none_vfr = none;
  none_vfr.fps = 60;
  none_vfr.vfr = true;
  none_vfr.exposure_dip = true;
  add("60vfr_h264_nopierce.mp4", none_vfr);
  return suite;
}

}  // namespace stemcut::synth
