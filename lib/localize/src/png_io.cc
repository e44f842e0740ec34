#include "png_io.h"

#include <png.h>

#include <cstdio>
#include <cstring>
#include <new>
#include <stdexcept>

#include "stemcut/core/error.h"

namespace stemcut::localize::png {
namespace {

struct ReadState {
  const std::string* bytes = nullptr;
  size_t offset = 0;
  char message[256] = {};
};

void ReadBytes(png_structp p, png_bytep out, png_size_t length) {
  auto* s = static_cast<ReadState*>(png_get_io_ptr(p));
  if (s->offset + length > s->bytes->size()) png_error(p, "the file ends inside the image data");
  std::memcpy(out, s->bytes->data() + s->offset, length);
  s->offset += length;
}

void OnError(png_structp p, png_const_charp message) {
  auto* s = static_cast<ReadState*>(png_get_error_ptr(p));
  std::strncpy(s->message, message, sizeof(s->message) - 1);
  png_longjmp(p, 1);
}

void OnWarning(png_structp, png_const_charp) {}

void Append(png_structp p, png_bytep data, png_size_t length) {
  static_cast<std::string*>(png_get_io_ptr(p))->append(reinterpret_cast<const char*>(data), length);
}

void Flush(png_structp) {}

std::string Encode(const uint8_t* data, int width, int height, int bit_depth, int color_type,
                   size_t row_bytes) {
  std::string out;
  png_structp p = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!p) throw std::bad_alloc();
  png_infop info = png_create_info_struct(p);
  if (!info) {
    png_destroy_write_struct(&p, nullptr);
    throw std::bad_alloc();
  }
  std::vector<png_bytep> rows(static_cast<size_t>(height));
  for (int y = 0; y < height; ++y)
    rows[static_cast<size_t>(y)] = const_cast<png_bytep>(data + static_cast<size_t>(y) * row_bytes);
  if (setjmp(png_jmpbuf(p))) {
    png_destroy_write_struct(&p, &info);
    throw std::runtime_error("PNG encoding failed");
  }
  png_set_write_fn(p, &out, &Append, &Flush);
  png_set_IHDR(p, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
               bit_depth, color_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(p, 3);
  png_write_info(p, info);
  if (bit_depth == 16) png_set_swap(p);  // PNG stores 16-bit samples big-endian
  png_write_image(p, rows.data());
  png_write_end(p, nullptr);
  png_destroy_write_struct(&p, &info);
  return out;
}

}  // namespace

Image Decode(const std::string& bytes, const std::string& path) {
  if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) != 0) {
    throw InputError(InFile(path), "not a PNG file");
  }
  ReadState state;
  state.bytes = &bytes;
  Image image;
  std::vector<png_bytep> rows;
  png_structp p = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, &OnError, &OnWarning);
  if (!p) throw std::bad_alloc();
  png_infop info = png_create_info_struct(p);
  if (!info) {
    png_destroy_read_struct(&p, nullptr, nullptr);
    throw std::bad_alloc();
  }
  volatile bool unsupported = false;
  if (setjmp(png_jmpbuf(p))) {
    png_destroy_read_struct(&p, &info, nullptr);
    if (unsupported) {
      throw InputError(InFile(path), std::string(state.message));
    }
    throw InputError(InFile(path), std::string("corrupt PNG: ") + state.message);
  }
  png_set_read_fn(p, &state, &ReadBytes);
  png_set_user_limits(p, 16384, 16384);
  png_read_info(p, info);
  const png_uint_32 w = png_get_image_width(p, info), h = png_get_image_height(p, info);
  const int depth = png_get_bit_depth(p, info), type = png_get_color_type(p, info);
  image.width = static_cast<int>(w), image.height = static_cast<int>(h), image.bit_depth = depth;
  if (depth == 8 && (type == PNG_COLOR_TYPE_RGB || type == PNG_COLOR_TYPE_RGB_ALPHA)) {
    if (type == PNG_COLOR_TYPE_RGB_ALPHA) png_set_strip_alpha(p);
    image.channels = 3;
    image.rgb.resize(static_cast<size_t>(w) * h * 3);
    rows.resize(h);
    for (png_uint_32 y = 0; y < h; ++y) rows[y] = image.rgb.data() + static_cast<size_t>(y) * w * 3;
  } else if (depth == 16 && type == PNG_COLOR_TYPE_GRAY) {
    png_set_swap(p);
    image.channels = 1;
    image.gray16.resize(static_cast<size_t>(w) * h);
    rows.resize(h);
    for (png_uint_32 y = 0; y < h; ++y)
      rows[y] = reinterpret_cast<png_bytep>(image.gray16.data() + static_cast<size_t>(y) * w);
  } else {
    unsupported = true;
    const char* kind = type == PNG_COLOR_TYPE_GRAY         ? "gray"
                       : type == PNG_COLOR_TYPE_GRAY_ALPHA ? "gray + alpha"
                       : type == PNG_COLOR_TYPE_PALETTE    ? "palette"
                       : type == PNG_COLOR_TYPE_RGB        ? "RGB"
                                                           : "RGBA";
    std::snprintf(state.message, sizeof(state.message),
                  "a %d-bit %s PNG: expected 8-bit RGB (colour) or 16-bit gray (depth)", depth,
                  kind);
    png_longjmp(p, 1);
  }
  png_read_update_info(p, info);
  png_read_image(p, rows.data());
  png_read_end(p, nullptr);
  png_destroy_read_struct(&p, &info, nullptr);
  return image;
}

std::string EncodeRgb8(const uint8_t* rgb, int width, int height) {
  return Encode(rgb, width, height, 8, PNG_COLOR_TYPE_RGB, static_cast<size_t>(width) * 3);
}

std::string EncodeGray16(const uint16_t* gray, int width, int height) {
  return Encode(reinterpret_cast<const uint8_t*>(gray), width, height, 16, PNG_COLOR_TYPE_GRAY,
                static_cast<size_t>(width) * 2);
}

}  // namespace stemcut::localize::png
