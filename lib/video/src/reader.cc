#include "stemcut/video/reader.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <system_error>
#include <vector>

#include "stemcut/core/error.h"
#include "stemcut/video/sequence.h"

namespace stemcut::video {
namespace {

std::string AvError(int code) {
  char buffer[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, buffer, sizeof(buffer));
  return buffer;
}

// Planar YUV layouts handed out as they are; anything else is converted.
bool IsPlanarYuv(AVPixelFormat f) {
  switch (f) {
    case AV_PIX_FMT_YUV420P:
    case AV_PIX_FMT_YUVJ420P:
    case AV_PIX_FMT_YUV422P:
    case AV_PIX_FMT_YUVJ422P:
    case AV_PIX_FMT_YUV444P:
    case AV_PIX_FMT_YUVJ444P:
      return true;
    default:
      return false;
  }
}

}  // namespace

struct VideoReader::Impl {
  VideoInfo info;
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVPacket* packet = nullptr;
  AVFrame* frame = nullptr;
  AVFrame* converted = nullptr;  // for pixel formats that are not planar YUV
  SwsContext* sws = nullptr;
  int stream_index = -1;
  AVRational time_base{0, 1};
  int64_t start_pts = 0;
  int64_t next_index = 0;
  int64_t last_pts = INT64_MIN;
  int64_t errors = 0;
  bool flushing = false;
  bool finished = false;
  std::vector<double> frame_times_s;  // an image sequence's timestamps file, relative
  std::string timestamps_file;
  int64_t sequence_frames = -1;
  // A skim's record of every video packet's timestamp (ReaderOptions::skim),
  // sorted into presentation order once the skim has ended.
  bool skim = false;
  bool packets_timed = true;         // no packet lacked a timestamp
  bool skim_complete = false;        // the skim reached the end of the stream
  bool numbered_by_packets = false;  // after SeekToKeyframe, by a whole skim's record
  bool unnumbered = false;           // after SeekToKeyframe, without that record
  std::vector<int64_t> packet_pts;

  ~Impl() {
    sws_freeContext(sws);
    av_frame_free(&converted);
    av_frame_free(&frame);
    av_packet_free(&packet);
    avcodec_free_context(&codec);
    avformat_close_input(&format);
  }

  // Feeds the decoder until it yields a frame; false at the end of the stream.
  bool Receive() {
    while (true) {
      const int rc = avcodec_receive_frame(codec, frame);
      if (rc == 0) return true;
      if (rc == AVERROR_EOF) return false;
      if (rc != AVERROR(EAGAIN)) ++errors;  // a frame the decoder could not rebuild
      if (flushing) return false;
      SendNextPacket();
    }
  }

  // Sends the next packet of the video stream, or the end-of-stream flush.
  void SendNextPacket() {
    while (true) {
      if (av_read_frame(format, packet) < 0) {
        avcodec_send_packet(codec, nullptr);  // drain the frames the decoder holds
        flushing = true;
        return;
      }
      const bool ours = packet->stream_index == stream_index;
      if (ours && skim && !numbered_by_packets) {
        if (packet->pts == AV_NOPTS_VALUE)
          packets_timed = false;
        else
          packet_pts.push_back(packet->pts);
      }
      const int sent = ours ? avcodec_send_packet(codec, packet) : 0;
      av_packet_unref(packet);
      if (sent < 0) ++errors;  // a damaged packet: skip it
      if (ours) return;
    }
  }
};

VideoReader::VideoReader(const std::string& path, const ReaderOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.info.path = path;
  const SourceLocation where = InFile(path);
  if (options.decoder_threads < 1) throw InputError("decoder threads must be ≥ 1");
  if (!(options.sequence_fps >= 0.0 && options.sequence_fps <= 1e7)) {
    throw InputError("the sequence frame rate must be 0 (none) or in (0, 10000000] frames/s");
  }
  av_log_set_level(AV_LOG_QUIET);
  std::error_code ec;
  if (IsImageSequencePath(path)) {
    // Images carry no time: image2 is opened at the capture rate given, or
    // at 1 frame/s and the times replaced by the timestamps file's.
    const ImageSequence sequence = FindImageSequence(path);
    m.sequence_frames = static_cast<int64_t>(sequence.files.size());
    if (!sequence.timestamps_file.empty()) {
      m.timestamps_file = sequence.timestamps_file;
      m.frame_times_s = ReadFrameTimestamps(sequence.timestamps_file);
      m.info.time_source = "timestamps file";
    } else if (options.sequence_fps > 0.0) {
      m.info.time_source = "frame rate";
    } else {
      throw InputError(where,
                       "an image sequence holds no times: give its capture rate (--frame-rate FPS) "
                       "or put a timestamps.csv, one time in seconds per frame, beside the frames");
    }
    AVDictionary* demuxer_options = nullptr;
    const double rate = m.frame_times_s.empty() ? options.sequence_fps : 1.0;
    av_dict_set(&demuxer_options, "framerate", fmt::format("{:.17g}", rate).c_str(), 0);
    av_dict_set(&demuxer_options, "start_number", std::to_string(sequence.first_number).c_str(), 0);
    const int rc = avformat_open_input(&m.format, sequence.pattern.c_str(),
                                       av_find_input_format("image2"), &demuxer_options);
    av_dict_free(&demuxer_options);
    if (rc < 0) throw InputError(where, "not a readable image sequence (" + AvError(rc) + ")");
  } else {
    if (!std::filesystem::exists(path, ec)) throw InputError(where, "no such file");
    if (std::filesystem::file_size(path, ec) == 0)
      throw InputError(where, "empty file (0 bytes), not a video");
    if (int rc = avformat_open_input(&m.format, path.c_str(), nullptr, nullptr); rc < 0) {
      throw InputError(where, "not a readable video (" + AvError(rc) + ")");
    }
  }
  if (int rc = avformat_find_stream_info(m.format, nullptr); rc == AVERROR_EOF) {
    throw InputError(where, "the video has no decodable frames");
  } else if (rc < 0) {
    throw InputError(where, "not a readable video: no stream information (" + AvError(rc) + ")");
  }
  const AVCodec* decoder = nullptr;
  m.stream_index = av_find_best_stream(m.format, AVMEDIA_TYPE_VIDEO, -1, -1, &decoder, 0);
  if (m.stream_index < 0 || decoder == nullptr) {
    throw InputError(where, "not a video: the file has no decodable video stream");
  }
  AVStream* stream = m.format->streams[m.stream_index];
  m.codec = avcodec_alloc_context3(decoder);
  if (!m.codec) throw std::bad_alloc();
  avcodec_parameters_to_context(m.codec, stream->codecpar);
  m.codec->thread_count = options.decoder_threads;
  m.skim = options.skim && m.sequence_frames < 0;
  if (m.skim) {
    m.codec->skip_frame = AVDISCARD_BIDIR;
    m.codec->skip_loop_filter = AVDISCARD_ALL;
  }
  if (int rc = avcodec_open2(m.codec, decoder, nullptr); rc < 0) {
    throw InputError(where, "cannot open the video decoder (" + AvError(rc) + ")");
  }
  if (m.codec->width <= 0 || m.codec->height <= 0) {
    throw InputError(where, "not a video: the video stream has no frame size");
  }
  m.packet = av_packet_alloc();
  m.frame = av_frame_alloc();
  if (!m.packet || !m.frame) throw std::bad_alloc();
  m.time_base = stream->time_base;
  m.start_pts = stream->start_time == AV_NOPTS_VALUE ? 0 : stream->start_time;
  m.info.start_time_s = static_cast<double>(m.start_pts) * av_q2d(stream->time_base);

  m.info.width = m.codec->width;
  m.info.height = m.codec->height;
  const AVRational rate =
      stream->avg_frame_rate.num > 0 ? stream->avg_frame_rate : stream->r_frame_rate;
  m.info.fps_nominal = rate.den > 0 ? av_q2d(rate) : 0.0;
  m.info.container_frames = stream->nb_frames > 0 ? stream->nb_frames : -1;
  if (stream->duration != AV_NOPTS_VALUE && stream->duration > 0) {
    m.info.declared_duration_s = static_cast<double>(stream->duration) * av_q2d(m.time_base);
  } else if (m.format->duration != AV_NOPTS_VALUE && m.format->duration > 0) {
    m.info.declared_duration_s = static_cast<double>(m.format->duration) / AV_TIME_BASE;
  }
  if (m.info.time_source != "container") {
    // image2 states its length from the rate it was opened at, which is not
    // the scene's when a timestamps file holds the times.
    m.info.declared_duration_s = -1.0;
    m.info.container_frames = m.sequence_frames;
    if (!m.frame_times_s.empty()) {
      const double span = m.frame_times_s.back();
      m.info.fps_nominal =
          span > 0.0 ? static_cast<double>(m.frame_times_s.size() - 1) / span : 0.0;
    }
  }
  m.info.codec = decoder->name;
  m.info.has_b_frames = stream->codecpar->video_delay > 0 || m.codec->has_b_frames > 0;
  m.info.timestamp_tick_s = av_q2d(m.time_base);
  if (!m.frame_times_s.empty()) m.info.timestamp_tick_s = 1e-9;  // the file's resolution, at best
  const char* pix = av_get_pix_fmt_name(m.codec->pix_fmt);
  m.info.pixel_format = pix ? pix : "unknown";
}

VideoReader::~VideoReader() = default;

const VideoInfo& VideoReader::info() const {
  return impl_->info;
}

int64_t VideoReader::decode_errors() const {
  return impl_->errors;
}

bool VideoReader::Next(FrameView* out) {
  Impl& m = *impl_;
  if (m.finished) return false;
  av_frame_unref(m.frame);
  if (!m.Receive()) {
    m.finished = true;
    if (m.skim) m.skim_complete = true;
    if (!m.frame_times_s.empty() && m.next_index != static_cast<int64_t>(m.frame_times_s.size())) {
      throw InputError(InFile(m.timestamps_file),
                       fmt::format("{} times for {} frames: one time per frame",
                                   m.frame_times_s.size(), m.next_index));
    }
    return false;
  }
  AVFrame* f = m.frame;
  const auto format = static_cast<AVPixelFormat>(f->format);
  if (!IsPlanarYuv(format)) {
    if (!m.converted) {
      m.converted = av_frame_alloc();
      if (!m.converted) throw std::bad_alloc();
      m.converted->format = AV_PIX_FMT_YUV444P;
      m.converted->width = f->width;
      m.converted->height = f->height;
      if (av_frame_get_buffer(m.converted, 32) < 0) throw std::bad_alloc();
    }
    m.sws = sws_getCachedContext(m.sws, f->width, f->height, format, f->width, f->height,
                                 AV_PIX_FMT_YUV444P, SWS_POINT, nullptr, nullptr, nullptr);
    if (!m.sws) throw InputError(InFile(m.info.path), "unsupported pixel format");
    sws_scale(m.sws, f->data, f->linesize, 0, f->height, m.converted->data, m.converted->linesize);
    f = m.converted;
  }
  const AVPixFmtDescriptor* desc = av_pix_fmt_desc_get(static_cast<AVPixelFormat>(f->format));
  const int64_t pts = m.frame->best_effort_timestamp;
  if (m.numbered_by_packets) {
    const auto at = std::lower_bound(m.packet_pts.begin(), m.packet_pts.end(), pts);
    out->index = at != m.packet_pts.end() && *at == pts ? at - m.packet_pts.begin() : -1;
  } else {
    out->index = m.skim || m.unnumbered ? -1 : m.next_index++;
  }
  out->keyframe = m.frame->key_frame != 0;
  out->width = f->width;
  out->height = f->height;
  out->y = f->data[0];
  out->y_stride = f->linesize[0];
  out->u = f->data[1];
  out->v = f->data[2];
  out->uv_stride = f->linesize[1];
  out->chroma_shift_x = desc->log2_chroma_w;
  out->chroma_shift_y = desc->log2_chroma_h;
  out->pts_known = pts != AV_NOPTS_VALUE && pts > m.last_pts;
  if (!m.frame_times_s.empty()) {
    if (out->index >= static_cast<int64_t>(m.frame_times_s.size())) {
      throw InputError(
          InFile(m.timestamps_file),
          fmt::format("{} times for a sequence of more frames", m.frame_times_s.size()));
    }
    out->pts_known = true;
    out->pts_s = m.frame_times_s[out->index];
  } else if (out->pts_known) {
    m.last_pts = pts;
    out->pts_s = static_cast<double>(pts - m.start_pts) * av_q2d(m.time_base);
  } else {
    out->pts_s = std::nan("");
  }
  return true;
}

int64_t VideoReader::skimmed_packets() const {
  return static_cast<int64_t>(impl_->packet_pts.size());
}

bool VideoReader::SeekToKeyframe(double pts_s) {
  Impl& m = *impl_;
  if (m.sequence_frames >= 0 || !std::isfinite(pts_s)) return false;
  const int64_t target = m.start_pts + std::llround(pts_s / av_q2d(m.time_base));
  if (av_seek_frame(m.format, m.stream_index, target, AVSEEK_FLAG_BACKWARD) < 0) return false;
  if (m.skim_complete && !m.numbered_by_packets && !m.unnumbered) {
    std::sort(m.packet_pts.begin(), m.packet_pts.end());
    // Two packets of one time cannot be told apart by it.
    m.numbered_by_packets =
        m.packets_timed && !m.packet_pts.empty() &&
        std::adjacent_find(m.packet_pts.begin(), m.packet_pts.end()) == m.packet_pts.end();
  }
  m.unnumbered = !m.numbered_by_packets;
  avcodec_flush_buffers(m.codec);
  m.codec->skip_frame = AVDISCARD_DEFAULT;
  m.codec->skip_loop_filter = AVDISCARD_DEFAULT;
  m.skim = false;
  m.flushing = false;
  m.finished = false;
  m.last_pts = INT64_MIN;
  return true;
}

}  // namespace stemcut::video
