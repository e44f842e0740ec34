#include "stemcut/video/review.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <opencv2/imgproc.hpp>

#include "frame_bgr.h"
#include "stemcut/core/atomic_file.h"
#include "stemcut/core/error.h"
#include "stemcut/plot/png.h"

namespace stemcut::video {
namespace {

plot::Color EventColor(EventKind k) {
  switch (k) {
    case EventKind::kLaserOn:
      return plot::Color::kVermilion;
    case EventKind::kPierce:
      return plot::Color::kGreen;
    case EventKind::kDetach:
      return plot::Color::kPurple;
    case EventKind::kLaserOff:
      return plot::Color::kOrange;
  }
  return plot::Color::kBlack;
}

cv::Scalar RoiColor(RoiKind k) {
  switch (k) {
    case RoiKind::kSpot:
      return {0, 94, 213};
    case RoiKind::kExit:
      return {115, 158, 0};
    case RoiKind::kFruit:
      return {167, 121, 204};
  }
  return {0, 0, 0};
}

}  // namespace

// A frame as BGR, from its planar YUV.
cv::Mat internal::ToBgr(const FrameView& f) {
  const cv::Mat y(f.height, f.width, CV_8UC1, const_cast<uint8_t*>(f.y), f.y_stride);
  const int cw = (f.width + (1 << f.chroma_shift_x) - 1) >> f.chroma_shift_x;
  const int ch = (f.height + (1 << f.chroma_shift_y) - 1) >> f.chroma_shift_y;
  const cv::Mat u(ch, cw, CV_8UC1, const_cast<uint8_t*>(f.u), f.uv_stride);
  const cv::Mat v(ch, cw, CV_8UC1, const_cast<uint8_t*>(f.v), f.uv_stride);
  cv::Mat u_full, v_full, ycrcb, bgr;
  cv::resize(u, u_full, y.size(), 0, 0, cv::INTER_LINEAR);
  cv::resize(v, v_full, y.size(), 0, 0, cv::INTER_LINEAR);
  cv::merge(std::vector<cv::Mat>{y, v_full, u_full}, ycrcb);
  cv::cvtColor(ycrcb, bgr, cv::COLOR_YCrCb2BGR);
  return bgr;
}

plot::Figure SignalsFigure(const VideoTiming& timing) {
  plot::Figure figure;
  // A trial of a recording by its name, recording.mp4#k.
  figure.title = std::filesystem::path(TimingName(timing)).filename().string();
  figure.x_label = "presentation time (s)";
  for (const Signal& s : timing.signals) {
    plot::Panel panel;
    panel.title = s.name;
    panel.y_label = s.name.find("px") != std::string::npos ? "pixels" : "luma levels";
    plot::Series line;
    line.x = timing.frame_times_s;
    line.y = s.value;
    line.color = plot::Color::kBlue;
    line.style =
        timing.frames <= 400 ? plot::Series::Style::kLinePoints : plot::Series::Style::kLine;
    line.line_width = 1.2;
    panel.series.push_back(line);
    panel.markers.push_back(
        {plot::Marker::Axis::kHorizontal, s.baseline, "baseline", plot::Color::kGray, true});
    if (std::isfinite(s.threshold)) {
      panel.markers.push_back(
          {plot::Marker::Axis::kHorizontal, s.threshold, "threshold", plot::Color::kBlack, true});
    }
    for (EventKind k : kEventKinds) {
      const auto& e = timing.at(k).event;
      if (!e) continue;
      panel.markers.push_back(
          {plot::Marker::Axis::kVertical, e->time_s, ToString(k), EventColor(k), true});
      if (e->refined_time_s && k == EventKind::kDetach) {
        panel.markers.push_back(
            {plot::Marker::Axis::kVertical, *e->refined_time_s, "release", EventColor(k), false});
      }
    }
    figure.panels.push_back(std::move(panel));
  }
  return figure;
}

void internal::ForEachFrameThrough(const VideoTiming& t, const std::string& file, int64_t last,
                                   const std::function<void(const FrameView&)>& fn) {
  // An image sequence timed from its rate was read at fps_nominal.
  ReaderOptions reader_options;
  if (t.info.time_source == "frame rate") reader_options.sequence_fps = t.info.fps_nominal;
  const std::string path = file.empty() ? t.path : file;
  FrameView f;
  if (t.trial && t.trial->first_frame > 0 && t.time_scale > 0.0) {
    VideoReader reader(path, reader_options);
    // Frame times of a timing are the reader's times the capture scale.
    constexpr double kSameTimeS = 1e-6;
    const double start_s = t.trial->start_s;
    if (reader.SeekToKeyframe(start_s / t.time_scale) && reader.Next(&f) && f.keyframe &&
        f.pts_known && f.pts_s * t.time_scale <= start_s + kSameTimeS) {
      // Decoded on to the trial's first frame, found by its time; a frame
      // after that time means it is not there (then from the start, below).
      bool more = true;
      while (more && !(f.pts_known && f.pts_s * t.time_scale >= start_s - kSameTimeS))
        more = reader.Next(&f);
      if (more && f.pts_s * t.time_scale <= start_s + kSameTimeS) {
        for (int64_t index = t.trial->first_frame; more && index <= last; ++index) {
          f.index = index;
          fn(f);
          more = reader.Next(&f);
        }
        return;
      }
    }
  }
  VideoReader reader(path, reader_options);
  while (reader.Next(&f) && f.index <= last) fn(f);
}

std::string ContactSheetPng(const VideoTiming& timing, int thumbnail_width_px,
                            const std::string& video_path) {
  // Which frames to show, and for which event row.
  std::vector<std::pair<EventKind, int64_t>> rows;
  std::map<int64_t, cv::Mat> wanted;
  std::map<int64_t, double> times;  // from the decode: a cached timing has no frame times
  for (EventKind k : kEventKinds) {
    const auto& e = timing.at(k).event;
    if (!e) continue;
    rows.emplace_back(k, e->frame);
    for (int64_t d = -2; d <= 2; ++d) {
      const int64_t index = e->frame + d;
      if (index >= FirstFrame(timing) && index < FirstFrame(timing) + timing.frames) wanted[index];
    }
  }
  const int tw = thumbnail_width_px;
  const int th = std::max(1, static_cast<int>(std::lround(tw * double(timing.info.height) /
                                                          std::max(1, timing.info.width))));
  const int label_h = 18, row_label_w = 90;
  if (!wanted.empty()) {
    internal::ForEachFrameThrough(
        timing, video_path, wanted.rbegin()->first, [&](const FrameView& f) {
          auto it = wanted.find(f.index);
          if (it == wanted.end()) return;
          cv::Mat bgr = internal::ToBgr(f);
          for (RoiKind k : kRoiKinds) {
            const auto& r = timing.rois[static_cast<int>(k)];
            if (r) cv::rectangle(bgr, cv::Rect(r->x, r->y, r->width, r->height), RoiColor(k), 1);
          }
          cv::resize(bgr, it->second, cv::Size(tw, th), 0, 0, cv::INTER_AREA);
          times[f.index] = f.pts_s * timing.time_scale;
        });
  }
  const int n_rows = std::max<int>(1, static_cast<int>(rows.size()));
  cv::Mat sheet(n_rows * (th + label_h) + 4, row_label_w + 5 * (tw + 4), CV_8UC3,
                cv::Scalar(255, 255, 255));
  if (rows.empty()) {
    cv::putText(sheet, "no events detected", cv::Point(8, 40), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  for (size_t r = 0; r < rows.size(); ++r) {
    const auto [kind, frame] = rows[r];
    const int y0 = static_cast<int>(r) * (th + label_h) + 2;
    cv::putText(sheet, ToString(kind), cv::Point(4, y0 + th / 2 + label_h),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    for (int64_t d = -2; d <= 2; ++d) {
      const int64_t index = frame + d;
      const int x0 = row_label_w + static_cast<int>(d + 2) * (tw + 4);
      auto it = wanted.find(index);
      if (it == wanted.end() || it->second.empty()) continue;
      it->second.copyTo(sheet(cv::Rect(x0, y0 + label_h, tw, th)));
      if (d == 0)
        cv::rectangle(sheet, cv::Rect(x0 - 2, y0 + label_h - 2, tw + 4, th + 4),
                      cv::Scalar(0, 0, 220), 2);
      const std::string label = fmt::format("#{}  {:.4f} s", index, times[index]);
      cv::putText(sheet, label, cv::Point(x0 + 2, y0 + label_h - 5), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                  cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
  }
  return plot::EncodePngBgr(sheet.data, sheet.cols, sheet.rows, sheet.step);
}

ReviewFiles WriteReview(const VideoTiming& timing, const std::string& dir) {
  const std::string stem = TimingFileStem(timing);
  const std::filesystem::path base = std::filesystem::path(dir) / stem;
  ReviewFiles files{base.string() + ".signals.svg", base.string() + ".signals.png",
                    base.string() + ".sheet.png"};
  const plot::Figure figure = SignalsFigure(timing);
  WriteFileAtomic(files.signals_svg, plot::RenderSvg(figure));
  WriteFileAtomic(files.signals_png, plot::RenderPng(figure));
  WriteFileAtomic(files.sheet_png, ContactSheetPng(timing));
  return files;
}

}  // namespace stemcut::video
