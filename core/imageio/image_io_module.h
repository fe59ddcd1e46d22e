// The boundary between core/image.cpp and the image codecs. OpenImageIO and the few hundred
// shared libraries it needs live in a separate shared module (libtetrast_imageio.so), loaded
// with dlopen the first time an image is read or written, so commands that touch no image
// (eval, mesh, sort) start without loading any of them. The interface is plain C so that the
// module and the program agree on it without sharing C++ types.
#pragma once

#include <cstddef>

extern "C" {

enum TetrastPixelType { TETRAST_U8 = 0, TETRAST_U16 = 1, TETRAST_HALF = 2, TETRAST_F32 = 3 };

// Receives the bytes of the encoded file (possibly in several pieces, in order).
typedef void (*TetrastSink)(void* ctx, const void* bytes, size_t n);
// Returns storage for n floats, owned by the caller of decode.
typedef float* (*TetrastAlloc)(void* ctx, size_t n);

struct TetrastImageIoApi {
    int abiVersion;  // kTetrastImageIoAbi
    // Encodes w×h×nch pixels of `dataType` (U8, U16 or F32) into a file of `fileType` whose
    // format is chosen by the extension of `name`; the file's bytes go to `sink` (nothing is
    // written to disk under `name`). `unassociated`: store the values as they are, with no
    // alpha conversion. Returns 0, or nonzero with a message in err[errlen].
    int (*encode)(const char* name, int w, int h, int nch, int fileType, int dataType,
                  const void* pixels, int unassociated, TetrastSink sink, void* ctx, char* err,
                  size_t errlen);
    // Decodes the file at `path` to float channels (the format's default conversion: 8/16-bit
    // k → k/(2^n−1); straight alpha premultiplied unless `storedValues`). The pixels go to
    // storage from `alloc`. Returns 0, or nonzero with a message in err[errlen].
    int (*decode)(const char* path, int storedValues, int* w, int* h, int* nch, TetrastAlloc alloc,
                  void* ctx, char* err, size_t errlen);
};

#define TETRAST_IMAGEIO_ABI 1
#define TETRAST_IMAGEIO_ENTRY "tetrast_imageio_api"
typedef const TetrastImageIoApi* (*TetrastImageIoEntry)(void);
}
