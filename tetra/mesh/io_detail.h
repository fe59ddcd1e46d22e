// Internal helpers shared by the mesh readers and writers (tetra/mesh/*.cpp): whole-file
// buffers, a located text cursor (std::from_chars on the buffer, no per-token iostreams),
// byte-order helpers for binary formats, the checks and field assembly several readers
// share, and the per-format entry points that mesh_io.cpp dispatches to. Not part of the
// public API.
#pragma once

#include <fmt/format.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "core/error.h"
#include "core/tet_mesh.h"
#include "tetra/mesh/mesh_io.h"

namespace tetrast::tetra::detail {

// The whole file as bytes; InputError naming the file if it cannot be read.
std::string readFileBytes(const std::filesystem::path& file);

// Writes `bytes` to `file` (InputError if it cannot be written).
void writeFileBytes(const std::filesystem::path& file, std::string_view bytes);

// A cursor over a text buffer that tracks 1-based line numbers. Tokens are separated by
// whitespace; with a comment character, the rest of a line after it is skipped. Errors are
// InputError "FILE:LINE: message".
class TextCursor {
  public:
    TextCursor(std::string_view text, std::string file, char comment = 0)
        : s_(text), file_(std::move(file)), comment_(comment) {}

    // Skips whitespace and comments; false at end of input.
    bool skipSpace();
    // Skips blanks and a comment on the current line only; true if a token follows on it.
    bool lineHasMore();
    // Moves to the start of the next line.
    void skipLine();
    // Moves to byte `pos`, which is on line `line`.
    void seek(size_t pos, int64_t line) {
        pos_ = pos;
        line_ = line;
    }
    // The rest of the current line (without the line break), consumed.
    std::string_view restOfLine();

    // The next token; at end of input throws "unexpected end of file, expected <what>".
    std::string_view token(std::string_view what);
    // The next token without consuming it (empty at end of input).
    std::string_view peek();
    double real(std::string_view what);        // any number (nan/inf parse; caller checks)
    double finiteReal(std::string_view what);  // error unless finite
    int64_t integer(std::string_view what);

    // Binary payload after a header line: skips to just past the line break.
    void startBinary();
    // Moves to the first token of item i of n (declared at line declLine); at end of input
    // fails with "unexpected end of file: I of the N <what> declared at line L were found".
    void expectItem(size_t i, size_t n, std::string_view what, int64_t declLine);

    // Consumes n bytes of binary payload starting here; "expected N bytes of <what> at
    // offset X, file has Y" when short. Returns a pointer to them.
    const char* binary(size_t n, std::string_view what);

    // Throws if n items of at least minBytes each cannot fit in the rest of the input and
    // they would need more than 1 MiB: guards allocations sized by header counts against
    // damaged or hostile files (the product is computed without overflow). Small counts are
    // left to the parse loop, whose end-of-file message says how many items were found.
    void requireRoom(size_t n, size_t minBytes, std::string_view what) const {
        const size_t left = s_.size() - pos_;
        size_t need = 0;
        const bool overflow = __builtin_mul_overflow(n, minBytes, &need);
        if (overflow || (need > left && need > (size_t{1} << 20)))
            failAt(line_, fmt::format("{} {} declared, but only {} bytes of the file are left "
                                      "(at least {} each needed)",
                                      n, what, left, minBytes));
    }

    int64_t line() const { return line_; }          // line of the current position
    int64_t tokenLine() const { return tokLine_; }  // line of the last token read
    size_t offset() const { return pos_; }
    size_t size() const { return s_.size(); }
    const std::string& file() const { return file_; }

    [[noreturn]] void fail(const std::string& msg) const { failAt(tokLine_, msg); }
    [[noreturn]] void failAt(int64_t line, const std::string& msg) const;
    [[noreturn]] void failOffset(size_t offset, const std::string& msg) const;

  private:
    // Skips blanks and comments, across line breaks with kCrossLines, else only on this line;
    // true if a token follows.
    template <bool kCrossLines>
    bool skipBlanks();

    std::string_view s_;
    std::string file_;
    char comment_;
    size_t pos_ = 0;
    int64_t line_ = 1;
    int64_t tokLine_ = 1;
};

// Parses a whole token as a number; false if it is not one (or has trailing characters).
bool parseReal(std::string_view tok, double& out);
bool parseInteger(std::string_view tok, int64_t& out);

// A token quoted and shortened for messages.
std::string quote(std::string_view tok);

bool iequals(std::string_view a, std::string_view b);

// Field names in files: spaces and '%' escaped as %XX (VTK legacy's convention).
std::string encodeName(const std::string& name);
std::string decodeName(std::string_view token);

template <typename T>
T byteSwap(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    std::memcpy(&v, b, sizeof(T));
    return v;
}

// Loads a T stored at p with the given byte order.
template <typename T>
T load(const char* p, bool bigEndian) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    if (bigEndian != (std::endian::native == std::endian::big)) v = byteSwap(v);
    return v;
}

// InputError naming `file` unless split is 5 or 6 (tets per hexahedron).
void checkSplit(int split, const std::string& file);

// Appends the ncomp components of a point array (npoints tuples of ncomp values) as point
// fields: "name" for one component, else "name_0", "name_1", ...
void appendComponentFields(TetMesh& mesh, const std::string& name, size_t ncomp, size_t npoints,
                           std::span<const double> values);

// Reads n node lines "id x y z" (Gmsh $Nodes, AVS UCD): appends the points to `mesh` and
// maps each file id to its vertex index in `index`. Duplicate ids and a short file are
// located errors; `declLine` is the line that declared n (for the message).
void readIdNodes(TextCursor& c, int64_t n, int64_t declLine, TetMesh& mesh,
                 std::unordered_map<int64_t, uint32_t>& index);

// Per-format readers (no validation; the caller runs validateMesh).
TetMesh readTetgen(const std::filesystem::path& file, const LoadOptions& opt, LoadReport& report);
TetMesh readVtkLegacy(const std::filesystem::path& file, const LoadOptions& opt,
                      LoadReport& report);
TetMesh readGmsh(const std::filesystem::path& file, const LoadOptions& opt, LoadReport& report);
TetMesh readAvsUcd(const std::filesystem::path& file, const LoadOptions& opt, LoadReport& report);
TetMesh readVtu(const std::filesystem::path& file, const LoadOptions& opt, LoadReport& report);

void writeTetgen(const std::filesystem::path& nodeFile, const std::filesystem::path& eleFile,
                 const TetMesh& mesh);
void writeVtkLegacy(const std::filesystem::path& file, const TetMesh& mesh);

// Splits a linear volume cell into tets conformingly: the cell is coned from its vertex
// with the smallest global id over the faces not containing it, and every quadrilateral
// face is cut along the diagonal from its own smallest-id vertex. Because that rule
// depends only on the face's global ids, neighbouring cells cut a shared face the same
// way. Tets come out positively oriented (swapped by signed volume) unless degenerate.
// `kind`: 12 hexahedron (VTK order), 13 wedge, 14 pyramid (VTK numbering).
void appendSplitCell(TetMesh& mesh, int vtkType, const uint32_t* ids);

// Appends the tets of VTK cells given as types, offsets (types.size() + 1) and
// connectivity: tetra kept, voxel/hexahedron/wedge/pyramid split, 0-2D cells counted in
// report.cellsSkipped, other 3D cells unsupported. `where(i)` locates cell i in messages.
void appendVtkCells(TetMesh& mesh, std::span<const int64_t> types, std::span<const size_t> offsets,
                    std::span<const int64_t> conn, size_t npoints, LoadReport& report,
                    const std::function<FileLoc(size_t)>& where);

}  // namespace tetrast::tetra::detail
