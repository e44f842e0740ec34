// Reading videos: container timestamps (CFR, VFR with dropped frames, the last
// frames an H.264 decoder flushes), and every kind of bad input.
#include "stemcut/video/reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "stemcut/video/features.h"
#include "stemcut/video/writer.h"
#include "test_util.h"

namespace stemcut::video {
namespace {

using stemcut::testing::InputErrorMessage;
using stemcut::testing::ScratchDir;
using stemcut::testing::WriteText;

// Writes frames (each a flat gray level equal to 10 × its index, capped) at `times`.
std::string WriteVideo(const std::filesystem::path& path, VideoCodec codec,
                       const std::vector<double>& times) {
  WriterOptions o;
  o.codec = codec;
  o.width = 64;
  o.height = 48;
  o.fps_nominal = 30;
  VideoWriter writer(path.string(), o);
  for (size_t i = 0; i < times.size(); ++i) {
    writer.Write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(std::min<double>(250, 10.0 * i))),
                 times[i]);
  }
  writer.Close();
  return path.string();
}

// Variable intervals and two dropped frames, as a phone writes them.
std::vector<double> VfrTimes() {
  std::vector<double> t{0.0};
  const double steps[] = {0.031, 0.036, 0.029, 0.067, 0.033, 0.030, 0.035, 0.066, 0.032, 0.034,
                          0.033, 0.031, 0.036, 0.029, 0.033, 0.034, 0.032, 0.033, 0.035, 0.031};
  for (double s : steps) t.push_back(t.back() + s);
  return t;
}

std::vector<double> DecodedTimes(const std::string& path, std::vector<bool>* known = nullptr) {
  VideoReader reader(path);
  FrameView f;
  std::vector<double> t;
  while (reader.Next(&f)) {
    t.push_back(f.pts_s);
    if (known) known->push_back(f.pts_known);
  }
  return t;
}

TEST(VideoReader, VfrTimestampsComeFromTheContainerForEveryFrameIncludingTheFlushedOnes) {
  const auto dir = ScratchDir("reader_vfr");
  const std::vector<double> truth = VfrTimes();
  const std::string path = WriteVideo(dir / "vfr.mp4", VideoCodec::kH264, truth);
  std::vector<bool> known;
  const std::vector<double> decoded = DecodedTimes(path, &known);
  ASSERT_EQ(decoded.size(), truth.size());
  for (size_t i = 0; i < truth.size(); ++i) {
    EXPECT_TRUE(known[i]) << "frame " << i;
    // mp4 keeps 1/90000 s ticks; the last frames (decoder flush) included,
    // where OpenCV 4.6's POS_MSEC reads 0.
    EXPECT_NEAR(decoded[i], truth[i], 1.5e-5) << "frame " << i;
  }
  // Frame index / nominal fps would be off by more than a frame here.
  EXPECT_GT(std::abs(decoded.back() - (truth.size() - 1) / 30.0), 0.04);
}

TEST(VideoReader, MjpegInMatroskaKeepsMillisecondTimestamps) {
  const auto dir = ScratchDir("reader_mkv");
  const std::vector<double> truth = VfrTimes();
  const std::vector<double> decoded =
      DecodedTimes(WriteVideo(dir / "vfr.mkv", VideoCodec::kMjpeg, truth));
  ASSERT_EQ(decoded.size(), truth.size());
  for (size_t i = 0; i < truth.size(); ++i)
    EXPECT_NEAR(decoded[i], truth[i], 0.0006) << "frame " << i;
}

TEST(VideoFeatures, GridHoldsTheCellMeansOfEveryFrame) {
  const auto dir = ScratchDir("features");
  const std::vector<double> truth = VfrTimes();
  const VideoFeatures f = ExtractFeatures(WriteVideo(dir / "v.mkv", VideoCodec::kMjpeg, truth));
  EXPECT_EQ(f.frames, static_cast<int64_t>(truth.size()));
  EXPECT_EQ(f.cols * f.cell_px, 64);
  // Frame 5 is flat gray 50, written as BT.601 video-range luma 16 + 219 * 50 / 255 = 59.
  for (size_t c = 0; c < f.cells(); ++c) EXPECT_NEAR(f.Luma(5)[c], 59, 2);
  for (size_t c = 0; c < f.cells(); ++c) EXPECT_NEAR(f.Luma(10)[c], 16 + 219 * 100 / 255.0, 2);
}

TEST(FillUnknownTimestamps, InterpolatesBetweenKnownNeighboursAndExtrapolatesAtTheEnds) {
  std::vector<double> t = {0.0, std::nan(""), 0.1, std::nan(""), std::nan("")};
  FillUnknownTimestamps("x.mp4", &t, {1, 0, 1, 0, 0});
  EXPECT_DOUBLE_EQ(t[1], 0.05);
  EXPECT_DOUBLE_EQ(t[3], 0.15);
  EXPECT_DOUBLE_EQ(t[4], 0.2);
  std::vector<double> none = {0.0, 0.0};
  EXPECT_NE(InputErrorMessage([&] {
              FillUnknownTimestamps("x.mp4", &none, {0, 0});
            }).find("no frame has"),
            std::string::npos);
}

TEST(VideoReaderBadInput, EachCaseNamesTheFileAndSaysWhatIsWrong) {
  const auto dir = ScratchDir("reader_bad");
  const std::string missing = (dir / "missing.mp4").string();
  EXPECT_EQ(InputErrorMessage([&] { VideoReader r(missing); }), missing + ": no such file");
  const std::string empty = WriteText(dir / "empty.mp4", "");
  EXPECT_EQ(InputErrorMessage([&] { VideoReader r(empty); }),
            empty + ": empty file (0 bytes), not a video");
  const std::string text = WriteText(dir / "notes.mp4", "trial_id,spot_diameter_mm\nA1,0.5\n");
  EXPECT_NE(InputErrorMessage([&] { VideoReader r(text); }).find(text + ": not a readable video"),
            std::string::npos);
  EXPECT_NE(InputErrorMessage([&] { VideoReader r(dir.string()); }).find("is a directory"),
            std::string::npos);
  // Truncated: the first 40% of a real file (its index is at the end, so it cannot be opened).
  const std::string whole = WriteVideo(dir / "whole.mp4", VideoCodec::kH264, VfrTimes());
  const std::string bytes = stemcut::testing::ReadText(whole);
  const std::string cut = WriteText(dir / "truncated.mp4", bytes.substr(0, bytes.size() * 2 / 5));
  EXPECT_NE(InputErrorMessage([&] { ExtractFeatures(cut); }).find(cut + ": "), std::string::npos);
  // An audio-like container with no video stream: a Matroska file whose only
  // content is a header is "not a video" or "no decodable frames", never a crash.
  const std::string header_only = WriteText(dir / "header.mkv", bytes.substr(0, 64));
  EXPECT_NE(InputErrorMessage([&] { ExtractFeatures(header_only); }).find(header_only + ": "),
            std::string::npos);
}

TEST(VideoReaderBadInput, AVideoStreamWithNoFramesIsAnError) {
  const auto dir = ScratchDir("reader_no_frames");
  for (const char* name : {"none.mkv", "none.mp4"}) {
    const std::string path =
        WriteVideo(dir / name, name[5] == 'k' ? VideoCodec::kMjpeg : VideoCodec::kH264, {});
    // The muxers leave no usable stream behind: either message names the file.
    const std::string message = InputErrorMessage([&] { ExtractFeatures(path); });
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
    EXPECT_TRUE(message.find("no decodable") != std::string::npos ||
                message.find("not a readable video") != std::string::npos)
        << message;
  }
}

TEST(VideoReaderBadInput, TruncatedMatroskaDecodesWhatIsThereOrSaysSo) {
  const auto dir = ScratchDir("reader_truncated_mkv");
  const std::string whole = WriteVideo(dir / "whole.mkv", VideoCodec::kMjpeg, VfrTimes());
  const std::string bytes = stemcut::testing::ReadText(whole);
  const std::string cut = WriteText(dir / "half.mkv", bytes.substr(0, bytes.size() / 2));
  // Matroska streams: the first half still holds whole frames, which decode
  // with their own timestamps; the damaged tail is skipped...
  VideoReader reader(cut);
  FrameView frame;
  std::vector<double> pts;
  while (reader.Next(&frame)) pts.push_back(frame.pts_s);
  ASSERT_GT(pts.size(), 3u);
  EXPECT_LT(pts.size(), VfrTimes().size());
  EXPECT_NEAR(pts[3], VfrTimes()[3], 0.0006);
  EXPECT_NEAR(reader.info().declared_duration_s, VfrTimes().back(), 0.1);
  // ...but the header still declares the whole size, so timing the file
  // is refused: its later events (laser_off, detach) would be missing or wrong.
  try {
    ExtractFeatures(cut);
    ADD_FAILURE() << "a truncated file was timed";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(
                              "half.mkv: the file has " + std::to_string(bytes.size() / 2) +
                              " bytes but its header declares " + std::to_string(bytes.size())));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("truncated, or still being written"));
  }
  EXPECT_NO_THROW(ExtractFeatures(whole));
}

TEST(VideoWriter, RefusesTimestampsThatDoNotIncreaseAndLeavesNoPartialFile) {
  const auto dir = ScratchDir("writer");
  {
    WriterOptions o;
    o.width = 64;
    o.height = 48;
    VideoWriter w((dir / "v.mp4").string(), o);
    w.Write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(0)), 0.0);
    EXPECT_THROW(w.Write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(0)), 0.0), std::invalid_argument);
    w.Close();
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "v.mp4"));
  try {
    WriterOptions o;
    o.width = 64;
    o.height = 48;
    VideoWriter w((dir / "w.mp4").string(), o);
    w.Write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(0)), 0.0);
    throw std::runtime_error("stop");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "w.mp4"));  // never closed: discarded
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().string().find(".partial"), std::string::npos) << entry.path();
  }
}

}  // namespace
}  // namespace stemcut::video
