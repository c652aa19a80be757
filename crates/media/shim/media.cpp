// The video and image-file half of OpenCV behind a C ABI, built as a shared object that
// mimesis loads only when a video or an image file is read or written: OpenCV's videoio and
// imgcodecs pull in GStreamer, FFmpeg and GDAL (about 240 shared libraries), which would
// otherwise be loaded by every command at start-up.
//
// Every function catches C++ exceptions and reports them through `err` (a NUL-terminated
// message of at most MM_ERR_LEN bytes); none lets one cross the ABI.
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <cstdlib>
#include <cstring>
#include <exception>
#include <vector>

#define MM_ERR_LEN 512

static void set_err(char *err, const char *msg) {
  if (err) {
    std::strncpy(err, msg, MM_ERR_LEN - 1);
    err[MM_ERR_LEN - 1] = '\0';
  }
}

#define GUARD(err, fail)                                                       \
  catch (const std::exception &e) {                                            \
    set_err(err, e.what());                                                    \
    return fail;                                                               \
  }                                                                            \
  catch (...) {                                                                \
    set_err(err, "unknown C++ exception");                                     \
    return fail;                                                               \
  }

// FFmpeg prints every decoding error of a corrupt or truncated file on stderr ("[h264 @ 0x…]
// no frame!"), before mimesis's own error says which file and what is wrong with it. Quiet
// unless the user asked for FFmpeg's log (OpenCV reads this variable when its FFmpeg backend
// starts, after the shim is loaded).
static const int ffmpeg_quiet = setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);
// When FFmpeg cannot open a file, the fallback must not be GStreamer: it reads nothing FFmpeg
// does not, and on a file it cannot play it prints GLib criticals ("Trying to dispose element
// pipeline0…") from its own threads, past OpenCV's log level. Off unless the user sets it.
static const int gstreamer_off = setenv("OPENCV_VIDEOIO_PRIORITY_GSTREAMER", "0", 0);

extern "C" {

// The ABI version: bumped whenever a signature below changes.
int mm_abi_version() { return 1; }

// Opens `path` with FFmpeg, falling back to any backend; NULL when neither opens it.
void *mm_capture_open(const char *path, char *err) {
  try {
    (void)ffmpeg_quiet;
    (void)gstreamer_off;
    auto *cap = new cv::VideoCapture(path, cv::CAP_FFMPEG);
    if (!cap->isOpened()) {
      // The other backends (image sequences, V4L) log their own failures as warnings
      // and errors; the caller reports one clear error instead.
      auto level = cv::utils::logging::getLogLevel();
      cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
      cap->open(path, cv::CAP_ANY);
      cv::utils::logging::setLogLevel(level);
    }
    if (!cap->isOpened()) {
      delete cap;
      set_err(err, "no video backend could open the file");
      return nullptr;
    }
    return cap;
  }
  GUARD(err, nullptr)
}

// Frame rate (frames/s), frame count (as the container says; may be 0 or wrong), width and
// height (pixels).
int mm_capture_props(void *cap, double *fps, double *count, double *width, double *height,
                     char *err) {
  try {
    auto *c = static_cast<cv::VideoCapture *>(cap);
    *fps = c->get(cv::CAP_PROP_FPS);
    *count = c->get(cv::CAP_PROP_FRAME_COUNT);
    *width = c->get(cv::CAP_PROP_FRAME_WIDTH);
    *height = c->get(cv::CAP_PROP_FRAME_HEIGHT);
    return 0;
  }
  GUARD(err, -1)
}

// Reads the next frame (BGR, 8 bits) into the cv::Mat `mat`: 1 a frame, 0 the end, -1 an
// error.
int mm_capture_read(void *cap, void *mat, char *err) {
  try {
    auto *c = static_cast<cv::VideoCapture *>(cap);
    auto *m = static_cast<cv::Mat *>(mat);
    return c->read(*m) && !m->empty() ? 1 : 0;
  }
  GUARD(err, -1)
}

void mm_capture_close(void *cap) {
  try {
    delete static_cast<cv::VideoCapture *>(cap);
  } catch (...) {
  }
}

// Opens a writer for frames of `width` × `height` pixels at `fps`, in the codec `fourcc`
// (four ASCII letters); NULL when it cannot. FFmpeg writes every codec; MJPG with a `quality`
// in 0–100 goes through OpenCV's own MJPEG writer, the one that honours a JPEG quality
// (FFmpeg's is driven by a bit rate instead). A negative `quality` keeps the codec's default.
void *mm_writer_open(const char *path, const char *fourcc, double fps, int width, int height,
                     int color, int quality, char *err) {
  try {
    int cc = cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]);
    cv::VideoWriter *w;
    if (quality >= 0 && cc == cv::VideoWriter::fourcc('M', 'J', 'P', 'G')) {
      std::vector<int> params{cv::VIDEOWRITER_PROP_QUALITY, quality};
      if (color == 0) {
        params.push_back(cv::VIDEOWRITER_PROP_IS_COLOR);
        params.push_back(0);
      }
      w = new cv::VideoWriter(path, cv::CAP_OPENCV_MJPEG, cc, fps, cv::Size(width, height),
                              params);
    } else {
      w = new cv::VideoWriter(path, cv::CAP_FFMPEG, cc, fps, cv::Size(width, height),
                              color != 0);
    }
    if (!w->isOpened()) {
      delete w;
      set_err(err, "no encoder for this codec and container");
      return nullptr;
    }
    return w;
  }
  GUARD(err, nullptr)
}

int mm_writer_write(void *writer, const void *mat, char *err) {
  try {
    static_cast<cv::VideoWriter *>(writer)->write(*static_cast<const cv::Mat *>(mat));
    return 0;
  }
  GUARD(err, -1)
}

// Flushes and closes the file; 0 on success.
int mm_writer_close(void *writer, char *err) {
  try {
    auto *w = static_cast<cv::VideoWriter *>(writer);
    w->release();
    delete w;
    return 0;
  }
  GUARD(err, -1)
}

// Reads an image file into `mat` with imread's `flags`: 1 read, 0 not an image OpenCV reads.
int mm_imread(const char *path, int flags, void *mat, char *err) {
  try {
    auto *m = static_cast<cv::Mat *>(mat);
    *m = cv::imread(path, flags);
    return m->empty() ? 0 : 1;
  }
  GUARD(err, -1)
}

// Writes `mat` to `path` in the format its extension names: 1 written, 0 refused.
int mm_imwrite(const char *path, const void *mat, char *err) {
  try {
    return cv::imwrite(path, *static_cast<const cv::Mat *>(mat)) ? 1 : 0;
  }
  GUARD(err, -1)
}

// Encodes `mat` as `ext` (".jpg", ".png") with imencode's `params` into a buffer the caller
// frees with mm_free; 1 encoded, 0 refused.
int mm_imencode(const char *ext, const void *mat, const int *params, int nparams,
                unsigned char **out, size_t *len, char *err) {
  try {
    std::vector<int> p(params, params + nparams);
    std::vector<unsigned char> buf;
    if (!cv::imencode(ext, *static_cast<const cv::Mat *>(mat), buf, p)) {
      return 0;
    }
    *out = new unsigned char[buf.size()];
    std::memcpy(*out, buf.data(), buf.size());
    *len = buf.size();
    return 1;
  }
  GUARD(err, -1)
}

void mm_free(unsigned char *buf) { delete[] buf; }

// Decodes an encoded image into `mat` with imdecode's `flags`: 1 decoded, 0 not an image.
int mm_imdecode(const unsigned char *buf, size_t len, int flags, void *mat, char *err) {
  try {
    auto *m = static_cast<cv::Mat *>(mat);
    cv::Mat raw(1, static_cast<int>(len), CV_8U, const_cast<unsigned char *>(buf));
    *m = cv::imdecode(raw, flags);
    return m->empty() ? 0 : 1;
  }
  GUARD(err, -1)
}

} // extern "C"
