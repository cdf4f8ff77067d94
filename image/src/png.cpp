#include "dmoe/image/png.h"

#include <png.h>
#include <zlib.h>

#include <csetjmp>
#include <cstring>
#include <vector>

#include "dmoe/core/error.h"

namespace dmoe::image {

// libpng reports errors by longjmp: the functions that call setjmp below hold
// no object with a destructor (the C++ state lives in their callers).
namespace {

struct Sink {
  std::string bytes;
};

void write_to_sink(png_structp png, png_bytep data, png_size_t size) {
  static_cast<Sink*>(png_get_io_ptr(png))->bytes.append(reinterpret_cast<const char*>(data), size);
}
void flush_sink(png_structp) {}

// cv::imencode(".png")'s settings when no parameter is given (OpenCV 4.6
// grfmt_png.cpp): the SUB filter, zlib level 1 and the Z_RLE strategy.
bool encode_rows(png_structp png, png_infop info, Sink* sink, int width, int height, int color_type,
                 png_bytep* rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_write_fn(png, sink, write_to_sink, flush_sink);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_compression_level(png, Z_BEST_SPEED);
  png_set_compression_strategy(png, Z_RLE);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8, color_type,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_set_bgr(png);
  png_write_image(png, rows);
  png_write_end(png, info);
  return true;
}

struct Source {
  const unsigned char* data;
  std::size_t size, pos;
};

void read_from_source(png_structp png, png_bytep out, png_size_t size) {
  auto* s = static_cast<Source*>(png_get_io_ptr(png));
  if (size > s->size - s->pos) png_error(png, "truncated PNG data");
  std::memcpy(out, s->data + s->pos, size);
  s->pos += size;
}

// As cv::imread(IMREAD_COLOR) (OpenCV 4.6 PngDecoder::readData).
bool read_header(png_structp png, png_infop info, Source* src, png_uint_32& width, png_uint_32& height) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_read_fn(png, src, read_from_source);
  png_read_info(png, info);
  int bit_depth = 0, color_type = 0;
  png_get_IHDR(png, info, &width, &height, &bit_depth, &color_type, nullptr, nullptr, nullptr);
  if (bit_depth == 16) png_set_strip_16(png);
  png_set_strip_alpha(png);
  if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if ((color_type & PNG_COLOR_MASK_COLOR) == 0 && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (color_type & PNG_COLOR_MASK_COLOR)
    png_set_bgr(png);
  else
    png_set_gray_to_rgb(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  return true;
}

bool read_rows(png_structp png, png_infop info, png_bytep* rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, info);
  return true;
}

}  // namespace

std::string encode_png(const cv::Mat& img) {
  int color_type = 0;
  switch (img.type()) {
    case CV_8UC1:
      color_type = PNG_COLOR_TYPE_GRAY;
      break;
    case CV_8UC3:
      color_type = PNG_COLOR_TYPE_RGB;
      break;
    case CV_8UC4:
      color_type = PNG_COLOR_TYPE_RGBA;
      break;
    default:
      throw Error(ExitCode::kSoftware, "", "png", "PNG encoding expects an 8-bit 1-, 3- or 4-channel image");
  }
  if (img.empty()) throw Error(ExitCode::kSoftware, "", "png", "PNG encoding of an empty image");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    throw Error(ExitCode::kSoftware, "", "png", "cannot create a libpng writer");
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(img.rows));
  for (int y = 0; y < img.rows; ++y) rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(img.ptr(y));
  Sink sink;
  const bool ok = encode_rows(png, info, &sink, img.cols, img.rows, color_type, rows.data());
  png_destroy_write_struct(&png, &info);
  if (!ok) throw Error(ExitCode::kSoftware, "", "png", "PNG encoding failed");
  return std::move(sink.bytes);
}

cv::Mat decode_png(std::string_view bytes, std::string_view source) {
  if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) != 0)
    throw_data_error(std::string(source), "png", "not a PNG (bad signature)");
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    throw Error(ExitCode::kSoftware, "", "png", "cannot create a libpng reader");
  }
  Source src{reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), 0};
  png_uint_32 width = 0, height = 0;
  cv::Mat out;
  bool ok = read_header(png, info, &src, width, height);
  if (ok && (width == 0 || height == 0 || width > 1u << 15 || height > 1u << 15 ||
             png_get_channels(png, info) != 3 || png_get_rowbytes(png, info) != width * 3)) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw_data_error(std::string(source), "png", "unsupported or implausible PNG layout");
  }
  if (ok) {
    out.create(static_cast<int>(height), static_cast<int>(width), CV_8UC3);
    std::vector<png_bytep> rows(height);
    for (png_uint_32 y = 0; y < height; ++y) rows[y] = out.ptr(static_cast<int>(y));
    ok = read_rows(png, info, rows.data());
  }
  png_destroy_read_struct(&png, &info, nullptr);
  if (!ok) throw_data_error(std::string(source), "png", "damaged PNG data");
  return out;
}

}  // namespace dmoe::image
