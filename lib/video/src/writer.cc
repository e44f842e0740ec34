#include "stemcut/video/writer.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
}

#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "stemcut/core/error.h"

namespace stemcut::video {

const char* ToString(VideoCodec codec) {
  return codec == VideoCodec::kH264 ? "h264" : "mjpeg";
}

bool FromString(std::string_view name, VideoCodec* codec) {
  if (name == "h264")
    *codec = VideoCodec::kH264;
  else if (name == "mjpeg")
    *codec = VideoCodec::kMjpeg;
  else
    return false;
  return true;
}

bool WriterOptions::Validate(std::string* error) const {
  if (width < 16 || height < 16 || width % 2 || height % 2) {
    *error = "frame size must be even and at least 16x16 pixels";
    return false;
  }
  if (!(fps_nominal > 0.0 && fps_nominal <= 10000.0)) {
    *error = "fps_nominal must be in (0, 10000]";
    return false;
  }
  if (ticks_per_second < 1000) {
    *error = "ticks_per_second must be at least 1000";
    return false;
  }
  return true;
}

struct VideoWriter::Impl {
  std::string path;       // the destination
  std::string temp_path;  // written here, renamed to `path` by Close()
  WriterOptions options;
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  cv::Mat i420;
  int64_t last_pts = INT64_MIN;
  bool open = false;

  ~Impl() {
    av_packet_free(&packet);
    av_frame_free(&frame);
    avcodec_free_context(&codec);
    if (format) {
      if (!(format->oformat->flags & AVFMT_NOFILE)) avio_closep(&format->pb);
      avformat_free_context(format);
    }
    if (!temp_path.empty()) {
      std::error_code ec;
      std::filesystem::remove(temp_path, ec);  // never leave half a video behind
    }
  }

  [[noreturn]] void Fail(const std::string& what, int rc) const {
    char buffer[AV_ERROR_MAX_STRING_SIZE] = {};
    av_strerror(rc, buffer, sizeof(buffer));
    throw InputError(InFile(path), what + " (" + buffer + ")");
  }

  void Drain(bool flush) {
    if (int rc = avcodec_send_frame(codec, flush ? nullptr : frame); rc < 0) Fail("encode", rc);
    while (true) {
      const int rc = avcodec_receive_packet(codec, packet);
      if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return;
      if (rc < 0) Fail("encode", rc);
      av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      if (int w = av_interleaved_write_frame(format, packet); w < 0) Fail("write", w);
    }
  }
};

VideoWriter::VideoWriter(const std::string& path, const WriterOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  m.options = options;
  std::string error;
  if (!options.Validate(&error)) throw InputError(InFile(path), error);
  av_log_set_level(AV_LOG_QUIET);
  const std::filesystem::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) std::filesystem::create_directories(target.parent_path(), ec);
  m.temp_path = (target.parent_path() /
                 ("." + target.stem().string() + ".partial" + target.extension().string()))
                    .string();
  if (int rc = avformat_alloc_output_context2(&m.format, nullptr, nullptr, path.c_str()); rc < 0) {
    m.Fail("no container for this file name", rc);
  }
  const bool h264 = options.codec == VideoCodec::kH264;
  const AVCodec* encoder =
      h264 ? avcodec_find_encoder_by_name("libx264") : avcodec_find_encoder(AV_CODEC_ID_MJPEG);
  if (!encoder)
    throw InputError(InFile(path), "this FFmpeg build has no " +
                                       std::string(ToString(options.codec)) + " encoder");
  m.stream = avformat_new_stream(m.format, nullptr);
  m.codec = avcodec_alloc_context3(encoder);
  m.frame = av_frame_alloc();
  m.packet = av_packet_alloc();
  if (!m.stream || !m.codec || !m.frame || !m.packet) throw std::bad_alloc();
  AVCodecContext* c = m.codec;
  c->width = options.width;
  c->height = options.height;
  c->time_base = AVRational{1, options.ticks_per_second};
  const int fps_den = 1000;
  c->framerate = AVRational{static_cast<int>(std::lround(options.fps_nominal * fps_den)), fps_den};
  c->pix_fmt = h264 ? AV_PIX_FMT_YUV420P : AV_PIX_FMT_YUVJ420P;
  c->thread_count = 1;  // deterministic output
  if (h264) {
    c->gop_size = options.gop_frames;
    av_opt_set(c->priv_data, "preset", "veryfast", 0);
    av_opt_set_int(c->priv_data, "crf", options.quality, 0);
  } else {
    c->flags |= AV_CODEC_FLAG_QSCALE;
    c->global_quality = FF_QP2LAMBDA * options.quality;
  }
  if (m.format->oformat->flags & AVFMT_GLOBALHEADER) c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  if (int rc = avcodec_open2(c, encoder, nullptr); rc < 0) m.Fail("cannot open the encoder", rc);
  avcodec_parameters_from_context(m.stream->codecpar, c);
  m.stream->time_base = c->time_base;
  m.stream->avg_frame_rate = c->framerate;
  if (!(m.format->oformat->flags & AVFMT_NOFILE)) {
    if (int rc = avio_open(&m.format->pb, m.temp_path.c_str(), AVIO_FLAG_WRITE); rc < 0) {
      m.Fail("cannot create the file", rc);
    }
  }
  m.format->flags |= AVFMT_FLAG_BITEXACT;  // no muxer version strings or dates
  if (int rc = avformat_write_header(m.format, nullptr); rc < 0)
    m.Fail("cannot write the header", rc);
  m.frame->format = c->pix_fmt;
  m.frame->width = c->width;
  m.frame->height = c->height;
  if (av_frame_get_buffer(m.frame, 0) < 0) throw std::bad_alloc();
  m.open = true;
}

// Without Close() the video is incomplete: the temporary file is removed.
VideoWriter::~VideoWriter() = default;

void VideoWriter::Write(const cv::Mat& bgr, double pts_s) {
  Impl& m = *impl_;
  if (!m.open) throw std::logic_error("VideoWriter::Write after Close");
  if (bgr.type() != CV_8UC3 || bgr.cols != m.options.width || bgr.rows != m.options.height) {
    throw std::invalid_argument("VideoWriter::Write: frame is not BGR of the configured size");
  }
  const int64_t pts = std::llround(pts_s * m.options.ticks_per_second);
  if (pts <= m.last_pts)
    throw std::invalid_argument("VideoWriter::Write: timestamps must increase");
  m.last_pts = pts;
  cv::cvtColor(bgr, m.i420, cv::COLOR_BGR2YUV_I420);
  if (av_frame_make_writable(m.frame) < 0) throw std::bad_alloc();
  const int w = m.options.width, h = m.options.height;
  const uint8_t* src = m.i420.ptr<uint8_t>();
  for (int y = 0; y < h; ++y)
    std::copy_n(src + y * w, w, m.frame->data[0] + y * m.frame->linesize[0]);
  src += w * h;
  for (int p = 1; p <= 2; ++p) {
    for (int y = 0; y < h / 2; ++y) {
      std::copy_n(src + y * (w / 2), w / 2, m.frame->data[p] + y * m.frame->linesize[p]);
    }
    src += (w / 2) * (h / 2);
  }
  m.frame->pts = pts;
  m.Drain(false);
}

void VideoWriter::Close() {
  Impl& m = *impl_;
  if (!m.open) return;
  m.open = false;
  m.Drain(true);
  if (int rc = av_write_trailer(m.format); rc < 0) m.Fail("cannot finish the file", rc);
  if (!(m.format->oformat->flags & AVFMT_NOFILE)) avio_closep(&m.format->pb);
  std::error_code ec;
  std::filesystem::rename(m.temp_path, m.path, ec);
  if (ec) throw InputError(InFile(m.path), "cannot write the file (" + ec.message() + ")");
  m.temp_path.clear();
}

}  // namespace stemcut::video
