// Legacy VTK reader ("VTK File Formats", VTK User's Guide ch. 19, legacy format), ASCII and
// BINARY (big-endian): UNSTRUCTURED_GRID (both the classic CELLS list and the 5.1
// OFFSETS/CONNECTIVITY form), STRUCTURED_POINTS, STRUCTURED_GRID and RECTILINEAR_GRID;
// POINT_DATA SCALARS (any component count, with or without LOOKUP_TABLE), VECTORS (kept as
// "<name>_magnitude") and FIELD arrays become named point fields; every other attribute and
// all CELL_DATA are parsed and skipped. Data types: bit, (unsigned_)char, (unsigned_)short,
// (unsigned_)int, (unsigned_)long (8 bytes, LP64), float, double, vtkIdType (4 bytes in
// binary, as VTK writes it), vtktypeint64/uint64. Strings are unsupported.
//
// Cells: tetra kept; voxel, hexahedron, wedge and pyramid split conformingly
// (detail::appendSplitCell); vertices, lines, polygons, strips and other 0-2D cells skipped
// and counted (LoadReport::cellsSkipped); other 3D cells (quadratic, polyhedra, ...) are
// unsupported rather than silently dropped.
#include <fmt/format.h>

#include <cmath>

#include "core/limits.h"
#include "tetra/mesh/io_detail.h"
#include "tetra/mesh/points.h"
#include "tetra/mesh/structured.h"

namespace tetrast::tetra::detail {

namespace {

enum class Kind {
    Bit,
    UChar,
    Char,
    UShort,
    Short,
    UInt,
    Int,
    ULong,
    Long,
    Float,
    Double,
    Int64,
    UInt64
};

struct DataType {
    Kind kind;
    size_t size;  // bytes in a binary file (bit: 0, packed)
    const char* name;
};

constexpr DataType kTypes[] = {
    {Kind::Bit, 0, "bit"},
    {Kind::UChar, 1, "unsigned_char"},
    {Kind::Char, 1, "char"},
    {Kind::UShort, 2, "unsigned_short"},
    {Kind::Short, 2, "short"},
    {Kind::UInt, 4, "unsigned_int"},
    {Kind::Int, 4, "int"},
    {Kind::ULong, 8, "unsigned_long"},
    {Kind::Long, 8, "long"},
    {Kind::Float, 4, "float"},
    {Kind::Double, 8, "double"},
    {Kind::Int, 4, "vtkIdType"},
    {Kind::Int64, 8, "vtktypeint64"},
    {Kind::UInt64, 8, "vtktypeuint64"},
    {Kind::Char, 1, "vtktypeint8"},
    {Kind::UChar, 1, "vtktypeuint8"},
    {Kind::Short, 2, "vtktypeint16"},
    {Kind::UShort, 2, "vtktypeuint16"},
    {Kind::Int, 4, "vtktypeint32"},
    {Kind::UInt, 4, "vtktypeuint32"},
    {Kind::Float, 4, "vtktypefloat32"},
    {Kind::Double, 8, "vtktypefloat64"},
};

double decode(const char* p, Kind k) {
    switch (k) {
        case Kind::UChar:
            return static_cast<double>(static_cast<unsigned char>(*p));
        case Kind::Char:
            return static_cast<double>(static_cast<signed char>(*p));
        case Kind::UShort:
            return static_cast<double>(load<uint16_t>(p, true));
        case Kind::Short:
            return static_cast<double>(load<int16_t>(p, true));
        case Kind::UInt:
            return static_cast<double>(load<uint32_t>(p, true));
        case Kind::Int:
            return static_cast<double>(load<int32_t>(p, true));
        case Kind::ULong:
        case Kind::UInt64:
            return static_cast<double>(load<uint64_t>(p, true));
        case Kind::Long:
        case Kind::Int64:
            return static_cast<double>(load<int64_t>(p, true));
        case Kind::Float:
            return static_cast<double>(load<float>(p, true));
        case Kind::Double:
            return load<double>(p, true);
        case Kind::Bit:
            break;
    }
    TETRAST_UNREACHABLE();
}

int64_t decodeInt(const char* p, Kind k) {
    switch (k) {
        case Kind::UChar:
            return static_cast<unsigned char>(*p);
        case Kind::Char:
            return static_cast<signed char>(*p);
        case Kind::UShort:
            return load<uint16_t>(p, true);
        case Kind::Short:
            return load<int16_t>(p, true);
        case Kind::UInt:
            return load<uint32_t>(p, true);
        case Kind::Int:
            return load<int32_t>(p, true);
        case Kind::ULong:
        case Kind::UInt64: {
            const uint64_t v = load<uint64_t>(p, true);
            return v > uint64_t{INT64_MAX} ? -1 : static_cast<int64_t>(v);
        }
        case Kind::Long:
        case Kind::Int64:
            return load<int64_t>(p, true);
        case Kind::Float:
            return static_cast<int64_t>(load<float>(p, true));
        case Kind::Double:
            return static_cast<int64_t>(load<double>(p, true));
        case Kind::Bit:
            break;
    }
    TETRAST_UNREACHABLE();
}

const char* cellTypeName(int64_t t) {
    switch (t) {
        case 0:
            return "VTK_EMPTY_CELL";
        case 1:
            return "VTK_VERTEX";
        case 2:
            return "VTK_POLY_VERTEX";
        case 3:
            return "VTK_LINE";
        case 4:
            return "VTK_POLY_LINE";
        case 5:
            return "VTK_TRIANGLE";
        case 6:
            return "VTK_TRIANGLE_STRIP";
        case 7:
            return "VTK_POLYGON";
        case 8:
            return "VTK_PIXEL";
        case 9:
            return "VTK_QUAD";
        case 10:
            return "VTK_TETRA";
        case 11:
            return "VTK_VOXEL";
        case 12:
            return "VTK_HEXAHEDRON";
        case 13:
            return "VTK_WEDGE";
        case 14:
            return "VTK_PYRAMID";
        case 15:
            return "VTK_PENTAGONAL_PRISM";
        case 16:
            return "VTK_HEXAGONAL_PRISM";
        case 24:
            return "VTK_QUADRATIC_TETRA";
        case 25:
            return "VTK_QUADRATIC_HEXAHEDRON";
        case 26:
            return "VTK_QUADRATIC_WEDGE";
        case 27:
            return "VTK_QUADRATIC_PYRAMID";
        case 29:
            return "VTK_TRIQUADRATIC_HEXAHEDRON";
        case 42:
            return "VTK_POLYHEDRON";
        default:
            return "VTK cell type";
    }
}

// 0-2D cell types (linear, quadratic and higher order) that a volume mesh skips.
bool isSurfaceOrLower(int64_t t) {
    switch (t) {
        case 0:
        case 1:
        case 2:
        case 3:
        case 4:
        case 5:
        case 6:
        case 7:
        case 8:
        case 9:
        case 21:
        case 22:
        case 23:
        case 28:
        case 30:
        case 34:
        case 35:
        case 36:
        case 68:
        case 69:
        case 70:
        case 75:
        case 76:
        case 77:
            return true;
        default:
            return false;
    }
}

}  // namespace

void appendVtkCells(TetMesh& mesh, std::span<const int64_t> types, std::span<const size_t> offsets,
                    std::span<const int64_t> conn, size_t npoints, LoadReport& report,
                    const std::function<FileLoc(size_t)>& where) {
    TETRAST_CHECK_EQ(offsets.size(), types.size() + 1);
    // "cell N" + sep in messages, unless the location already names the cell.
    auto cellName = [&](size_t i, const char* sep) {
        const FileLoc at = where(i);
        return at.element && at.elementKind == "cell" ? std::string()
                                                      : fmt::format("cell {}{}", i, sep);
    };
    mesh.tets.reserve(mesh.tets.size() + types.size());
    for (size_t i = 0; i < types.size(); ++i) {
        const int64_t type = types[i];
        const size_t b = offsets[i], np = offsets[i + 1] - b;
        if (isSurfaceOrLower(type)) {
            ++report.cellsSkipped;
            continue;
        }
        size_t expected = 0;
        switch (type) {
            case 10:
                expected = 4;
                break;
            case 11:
            case 12:
                expected = 8;
                break;
            case 13:
                expected = 6;
                break;
            case 14:
                expected = 5;
                break;
            default:
                TETRAST_UNSUPPORTED_AT(
                    where(i), fmt::format("{}type {} ({}); only linear tetra, voxel, hexahedron, "
                                          "wedge and pyramid volume cells are read",
                                          cellName(i, " has "), type, cellTypeName(type)));
        }
        if (np != expected)
            throw InputError(where(i),
                             fmt::format("{}({}) has {} points, expected {}", cellName(i, " "),
                                         cellTypeName(type), np, expected));
        uint32_t ids[8];
        for (size_t k = 0; k < np; ++k) {
            const int64_t v = conn[b + k];
            if (v < 0 || static_cast<size_t>(v) >= npoints)
                throw InputError(
                    where(i),
                    fmt::format("{}point index {} is out of range, expected 0..{} "
                                "({} points)",
                                cellName(i, ": "), v, static_cast<int64_t>(npoints) - 1, npoints));
            ids[k] = static_cast<uint32_t>(v);
        }
        if (type == 10) {
            mesh.tets.push_back({ids[0], ids[1], ids[2], ids[3]});
        } else if (type == 11) {
            // Voxel corners are in grid order; the hexahedron lists each face cyclically.
            const uint32_t h[8] = {ids[0], ids[1], ids[3], ids[2], ids[4], ids[5], ids[7], ids[6]};
            appendSplitCell(mesh, 12, h);
        } else {
            appendSplitCell(mesh, static_cast<int>(type), ids);
        }
    }
}

namespace {

enum class Section { Geometry, Point, Cell };

class VtkReader {
  public:
    VtkReader(std::string_view text, const std::filesystem::path& file, const LoadOptions& opt,
              LoadReport& report)
        : c_(text, file.string()), file_(file.string()), opt_(opt), report_(report) {}

    TetMesh read();

  private:
    DataType dataType(std::string_view tok);
    // Reads n values of type t (ASCII or binary). With checkFinite, a NaN/Inf is an error
    // naming the line (ASCII) or byte offset (binary).
    void values(const DataType& t, size_t n, std::vector<double>& out, std::string_view what,
                bool checkFinite);
    void indices(const DataType& t, size_t n, std::vector<int64_t>& out, std::string_view what);
    // The ASCII form of values (T = double) and indices (T = int64_t).
    template <typename T>
    void asciiValues(size_t n, std::vector<T>& out, std::string_view what, bool checkFinite);
    // Header steps: the "# vtk" line, title, ASCII/BINARY and DATASET type.
    void readHeader();
    // One keyword of the dataset body.
    void readKeyword(std::string_view kw);
    void readDataSection(std::string_view kw);
    void skipDatasetField();
    void readDimensions();
    void readSpacing(std::string_view kw);
    void readPoints();
    void readRectilinearAxis(std::string_view kw);
    size_t count(std::string_view what, int64_t max = int64_t{kNoTet});
    void requirePoints(std::string_view kw);
    void readCells();
    void readCellTypes();
    void readAttribute(std::string_view kw, Section s);
    void readField(Section s);
    void skipMetadata();
    void addPointField(const std::string& name, size_t ncomp, const std::vector<double>& v);
    void buildStructured();
    void buildUnstructured();
    std::string name() { return decodeName(c_.token("array name")); }

    TextCursor c_;
    std::string file_;
    const LoadOptions& opt_;
    LoadReport& report_;
    bool binary_ = false;
    std::string dataset_;
    bool structured_ = false;  // any dataset but UNSTRUCTURED_GRID
    int64_t datasetLine_ = 0;
    Section section_ = Section::Geometry;
    TetMesh mesh_;
    bool havePoints_ = false;
    size_t npoints_ = 0;
    bool haveDims_ = false;
    GridDims dims_;
    glm::dvec3 origin_{0.0}, spacing_{1.0};
    std::vector<double> rect_[3];
    bool haveRect_[3] = {false, false, false};
    // Unstructured cells: flattened ids with offsets, and where each cell starts in the
    // file (line for ASCII classic CELLS, byte offset for binary, -1 if unknown).
    bool haveCells_ = false, haveTypes_ = false;
    size_t ncells_ = 0;
    std::vector<int64_t> conn_;
    std::vector<size_t> offsets_;
    std::vector<int64_t> cellLoc_;
    int64_t cellsLine_ = 0;
    std::vector<int64_t> types_;
    std::vector<double> scratch_;
    int firstScalars_ = -1;  // field index of the first point SCALARS array
};

DataType VtkReader::dataType(std::string_view tok) {
    for (const auto& t : kTypes)
        if (iequals(tok, t.name)) return t;
    if (iequals(tok, "string") || iequals(tok, "utf8_string") || iequals(tok, "vtkstring"))
        TETRAST_UNSUPPORTED_AT(FileLoc::at(file_, c_.tokenLine()), "VTK string arrays");
    c_.fail(
        fmt::format("unknown data type {}, expected one of unsigned_char, char, "
                    "unsigned_short, short, unsigned_int, int, unsigned_long, long, float, "
                    "double, vtkIdType, bit",
                    quote(tok)));
}

size_t VtkReader::count(std::string_view what, int64_t max) {
    const int64_t n = c_.integer(what);
    if (n < 0 || n > max) c_.fail(fmt::format("{} {} out of range, expected 0..{}", what, n, max));
    return static_cast<size_t>(n);
}

template <typename T>
void VtkReader::asciiValues(size_t n, std::vector<T>& out, std::string_view what,
                            bool checkFinite) {
    constexpr bool kReal = std::is_same_v<T, double>;
    c_.requireRoom(n, 2, "values of " + std::string(what));
    requireMemory(n, sizeof(T), FileLoc::at(file_, c_.tokenLine()), what);
    out.resize(n);
    for (size_t i = 0; i < n; ++i) {
        if (!c_.skipSpace())
            c_.failAt(c_.line(), fmt::format("unexpected end of file: {} of {} values of {} "
                                             "were found",
                                             i, n, what));
        const std::string_view tok = c_.token(what);
        bool ok;
        if constexpr (kReal)
            ok = parseReal(tok, out[i]);
        else
            ok = parseInteger(tok, out[i]);
        if (!ok)
            c_.fail(fmt::format("expected value {} of {} of {} ({}), found {}", i + 1, n, what,
                                kReal ? "a number" : "an integer", quote(tok)));
        if constexpr (kReal)
            if (checkFinite && !std::isfinite(out[i]))
                c_.fail(fmt::format("value {} of {} of {} is {}, expected a finite number", i + 1,
                                    n, what, quote(tok)));
    }
}

void VtkReader::values(const DataType& t, size_t n, std::vector<double>& out, std::string_view what,
                       bool checkFinite) {
    if (!binary_) return asciiValues(n, out, what, checkFinite);
    c_.startBinary();
    const size_t start = c_.offset();
    if (t.kind == Kind::Bit) {
        const char* p = c_.binary((n + 7) / 8, what);
        requireMemory(n, sizeof(double), FileLoc::at(file_, c_.tokenLine()), what);
        out.resize(n);
        for (size_t i = 0; i < n; ++i)
            out[i] =
                static_cast<double>((static_cast<unsigned>(static_cast<unsigned char>(p[i / 8])) >>
                                     (7u - static_cast<unsigned>(i % 8))) &
                                    1u);
        return;
    }
    const char* p =
        c_.binary(checkedMul(n, t.size, FileLoc::at(file_, c_.tokenLine()), what), what);
    requireMemory(n, sizeof(out[0]), FileLoc::at(file_, c_.tokenLine()), what);
    out.resize(n);
    for (size_t i = 0; i < n; ++i) {
        out[i] = decode(p + i * t.size, t.kind);
        if (checkFinite && !std::isfinite(out[i]))
            c_.failOffset(start + i * t.size,
                          fmt::format("value {} of {} of {} is {}, expected a finite number", i + 1,
                                      n, what, out[i]));
    }
}

void VtkReader::indices(const DataType& t, size_t n, std::vector<int64_t>& out,
                        std::string_view what) {
    if (!binary_) return asciiValues(n, out, what, false);
    if (t.kind == Kind::Bit) c_.fail("bit arrays cannot hold " + std::string(what));
    c_.startBinary();
    const char* p =
        c_.binary(checkedMul(n, t.size, FileLoc::at(file_, c_.tokenLine()), what), what);
    requireMemory(n, sizeof(out[0]), FileLoc::at(file_, c_.tokenLine()), what);
    out.resize(n);
    for (size_t i = 0; i < n; ++i) out[i] = decodeInt(p + i * t.size, t.kind);
}

void VtkReader::requirePoints(std::string_view kw) {
    if (!havePoints_)
        c_.fail(
            fmt::format("{} before the points are defined (expected POINTS or DIMENSIONS "
                        "first)",
                        kw));
}

void VtkReader::addPointField(const std::string& name, size_t ncomp, const std::vector<double>& v) {
    appendComponentFields(mesh_, name, ncomp, npoints_, v);
}

void VtkReader::skipMetadata() {
    // METADATA blocks (VTK >= 8) end at the first empty line.
    c_.restOfLine();
    while (c_.offset() < c_.size()) {
        const std::string_view l = c_.restOfLine();
        if (l.find_first_not_of(" \t\r") == std::string_view::npos) break;
    }
}

void VtkReader::readField(Section s) {
    c_.token("field name");
    const size_t narrays = count("number of field arrays", 100000);
    for (size_t a = 0; a < narrays; ++a) {
        if (iequals(c_.peek(), "METADATA")) {
            c_.token("");
            skipMetadata();
        }
        const std::string arrayName = name();
        if (arrayName == "NULL_ARRAY") continue;
        const size_t ncomp = count("number of components", 1 << 20);
        const size_t ntuples = count("number of tuples");
        const DataType t = dataType(c_.token("data type"));
        const bool asField = s == Section::Point && ntuples == npoints_ && havePoints_ && ncomp > 0;
        values(t, ncomp * ntuples, scratch_, "field array " + arrayName, asField);
        if (asField) addPointField(arrayName, ncomp, scratch_);
    }
}

void VtkReader::readAttribute(std::string_view kw, Section s) {
    const size_t n = s == Section::Point ? npoints_ : ncells_;
    const bool point = s == Section::Point;
    if (iequals(kw, "SCALARS")) {
        const std::string nm = name();
        const DataType t = dataType(c_.token("data type"));
        size_t ncomp = 1;
        if (c_.lineHasMore()) ncomp = count("number of components", 4);
        if (ncomp == 0) c_.fail("SCALARS with 0 components, expected 1..4");
        if (iequals(c_.peek(), "LOOKUP_TABLE")) {
            c_.token("");
            c_.token("lookup table name");
        }
        values(t, n * ncomp, scratch_, "scalars " + nm, point);
        if (point) {
            // VTK's active scalars are the first SCALARS array, wherever it is listed.
            if (firstScalars_ < 0) firstScalars_ = static_cast<int>(mesh_.fields.size());
            addPointField(nm, ncomp, scratch_);
        }
    } else if (iequals(kw, "LOOKUP_TABLE")) {
        c_.token("lookup table name");
        const size_t size = count("lookup table size", 1 << 24);
        values(binary_ ? kTypes[1] : kTypes[9], 4 * size, scratch_, "lookup table", false);
    } else if (iequals(kw, "COLOR_SCALARS")) {
        c_.token("array name");
        const size_t nv = count("number of color components", 16);
        values(binary_ ? kTypes[1] : kTypes[9], nv * n, scratch_, "color scalars", false);
    } else if (iequals(kw, "VECTORS") || iequals(kw, "NORMALS")) {
        const std::string nm = name();
        const DataType t = dataType(c_.token("data type"));
        values(t, 3 * n, scratch_, std::string(kw) + " " + nm, false);
        if (point && iequals(kw, "VECTORS")) {
            std::vector<double> mag(n);
            for (size_t i = 0; i < n; ++i) {
                const double* v = &scratch_[3 * i];
                mag[i] = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            }
            mesh_.fields.push_back({nm + "_magnitude", std::move(mag)});
        }
    } else if (iequals(kw, "TEXTURE_COORDINATES")) {
        c_.token("array name");
        const size_t dim = count("texture coordinate dimension", 3);
        const DataType t = dataType(c_.token("data type"));
        values(t, dim * n, scratch_, "texture coordinates", false);
    } else if (iequals(kw, "TENSORS") || iequals(kw, "TENSORS6")) {
        c_.token("array name");
        const DataType t = dataType(c_.token("data type"));
        values(t, (iequals(kw, "TENSORS") ? 9 : 6) * n, scratch_, "tensors", false);
    } else if (iequals(kw, "GLOBAL_IDS") || iequals(kw, "PEDIGREE_IDS")) {
        c_.token("array name");
        const DataType t = dataType(c_.token("data type"));
        values(t, n, scratch_, std::string(kw), false);
    } else if (iequals(kw, "FIELD")) {
        readField(s);
    } else {
        c_.fail(
            fmt::format("unknown {} attribute {}, expected SCALARS, VECTORS, NORMALS, "
                        "TENSORS, TEXTURE_COORDINATES, COLOR_SCALARS, LOOKUP_TABLE, FIELD, "
                        "POINT_DATA or CELL_DATA",
                        point ? "POINT_DATA" : "CELL_DATA", quote(kw)));
    }
}

void VtkReader::readCells() {
    cellsLine_ = c_.tokenLine();
    const size_t n = count("number of cells");
    const size_t size = count("cell list size", INT64_MAX / 16);
    haveCells_ = true;
    if (iequals(c_.peek(), "OFFSETS")) {
        // VTK 5.1: CELLS <offsets> <connectivity>, then OFFSETS / CONNECTIVITY arrays.
        if (n == 0) c_.fail("CELLS with 0 offsets, expected at least 1");
        c_.token("");
        const DataType ot = dataType(c_.token("offsets data type"));
        std::vector<int64_t> off;
        indices(ot, n, off, "cell offsets");
        if (!iequals(c_.token("CONNECTIVITY"), "CONNECTIVITY"))
            c_.fail("expected CONNECTIVITY after the cell OFFSETS");
        const DataType ct = dataType(c_.token("connectivity data type"));
        indices(ct, size, conn_, "cell connectivity");
        ncells_ = n - 1;
        offsets_.resize(n);
        for (size_t i = 0; i < n; ++i) {
            if (off[i] < 0 || static_cast<size_t>(off[i]) > size ||
                (i > 0 && off[i] < off[i - 1]) || (i == 0 && off[i] != 0))
                throw InputError(
                    FileLoc::elem(file_, "cell offset", static_cast<int64_t>(i)),
                    fmt::format("offset {} is not in order within 0..{}", off[i], size));
            offsets_[i] = static_cast<size_t>(off[i]);
        }
        if (offsets_.back() != size)
            throw InputError(FileLoc::at(file_, cellsLine_),
                             fmt::format("last cell offset {} does not match the connectivity "
                                         "size {}",
                                         offsets_.back(), size));
        cellLoc_.assign(ncells_, -1);
        return;
    }
    // Classic form: per cell the point count followed by the point ids.
    c_.requireRoom(size, binary_ ? 4 : 2, "cell list values");
    c_.requireRoom(n, binary_ ? 4 : 2, "cells");
    ncells_ = n;
    offsets_.assign(n + 1, 0);
    cellLoc_.resize(n);
    conn_.clear();
    conn_.reserve(size);
    if (!binary_) {
        for (size_t i = 0; i < n; ++i) {
            c_.expectItem(i, n, "cells", cellsLine_);
            cellLoc_[i] = c_.line();
            const int64_t np = c_.integer("number of points in the cell");
            if (np < 0 || static_cast<size_t>(np) + 1 > size - conn_.size() - i)
                c_.fail(
                    fmt::format("cell {} has {} points, which overflows the cell list size "
                                "{} declared at line {}",
                                i, np, size, cellsLine_));
            for (int64_t k = 0; k < np; ++k) conn_.push_back(c_.integer("point index"));
            offsets_[i + 1] = conn_.size();
        }
        if (conn_.size() + n != size)
            c_.failAt(cellsLine_, fmt::format("cell list size {} does not match the {} values "
                                              "the {} cells use",
                                              size, conn_.size() + n, n));
        return;
    }
    c_.startBinary();
    const size_t start = c_.offset();
    const char* p = c_.binary(size * 4, "cell list (int32)");
    size_t pos = 0;
    for (size_t i = 0; i < n; ++i) {
        if (pos >= size)
            c_.failOffset(start + pos * 4,
                          fmt::format("cell list ends before cell {} of {}", i, n));
        cellLoc_[i] = static_cast<int64_t>(start + pos * 4);
        const int64_t np = load<int32_t>(p + 4 * pos++, true);
        if (np < 0 || static_cast<size_t>(np) > size - pos)
            c_.failOffset(
                start + (pos - 1) * 4,
                fmt::format("cell {} has {} points, which overflows the cell list", i, np));
        for (int64_t k = 0; k < np; ++k) conn_.push_back(load<int32_t>(p + 4 * pos++, true));
        offsets_[i + 1] = conn_.size();
    }
    if (pos != size)
        c_.failAt(cellsLine_, fmt::format("cell list size {} does not match the {} values the {} "
                                          "cells use",
                                          size, pos, n));
}

void VtkReader::readCellTypes() {
    const int64_t line = c_.tokenLine();
    const size_t n = count("number of cell types");
    if (haveCells_ && n != ncells_)
        c_.failAt(line, fmt::format("CELL_TYPES {}, expected {} (the CELLS count at line {})", n,
                                    ncells_, cellsLine_));
    indices(kTypes[6], n, types_, "cell types");
    haveTypes_ = true;
}

void VtkReader::buildUnstructured() {
    if (!haveCells_) throw InputError(FileLoc(file_), "UNSTRUCTURED_GRID without CELLS");
    if (!haveTypes_) throw InputError(FileLoc(file_), "UNSTRUCTURED_GRID without CELL_TYPES");
    if (types_.size() != ncells_)
        throw InputError(FileLoc(file_), fmt::format("CELL_TYPES {}, expected {} (the CELLS count "
                                                     "at line {})",
                                                     types_.size(), ncells_, cellsLine_));
    auto where = [&](size_t cell) {
        if (cellLoc_[cell] < 0) return FileLoc::elem(file_, "cell", static_cast<int64_t>(cell));
        return binary_ ? FileLoc::elem(file_, "offset", cellLoc_[cell])
                       : FileLoc::at(file_, cellLoc_[cell]);
    };
    appendVtkCells(mesh_, types_, offsets_, conn_, npoints_, report_, where);
}

void VtkReader::readHeader() {
    const std::string_view head = c_.restOfLine();
    if (head.size() < 14 || !iequals(head.substr(0, 5), "# vtk"))
        c_.failAt(1, fmt::format("not a legacy VTK file: expected '# vtk DataFile Version x.x', "
                                 "found {}",
                                 quote(head)));
    if (c_.offset() >= c_.size()) c_.failAt(2, "unexpected end of file, expected the title line");
    c_.restOfLine();  // title
    const std::string_view fmtTok = c_.token("ASCII or BINARY");
    if (iequals(fmtTok, "BINARY"))
        binary_ = true;
    else if (!iequals(fmtTok, "ASCII"))
        c_.fail(fmt::format("expected ASCII or BINARY, found {}", quote(fmtTok)));
    if (!iequals(c_.token("DATASET"), "DATASET"))
        c_.fail("expected DATASET after the file format line");
    dataset_ = std::string(c_.token("dataset type"));
    for (char& ch : dataset_) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    datasetLine_ = c_.tokenLine();
    if (dataset_ == "POLYDATA")
        c_.fail(
            "POLYDATA holds surfaces, not volume cells; expected UNSTRUCTURED_GRID, "
            "STRUCTURED_POINTS, STRUCTURED_GRID or RECTILINEAR_GRID");
    if (dataset_ != "UNSTRUCTURED_GRID" && dataset_ != "STRUCTURED_POINTS" &&
        dataset_ != "STRUCTURED_GRID" && dataset_ != "RECTILINEAR_GRID")
        c_.fail(
            fmt::format("unknown dataset {}, expected UNSTRUCTURED_GRID, STRUCTURED_POINTS, "
                        "STRUCTURED_GRID or RECTILINEAR_GRID",
                        quote(dataset_)));
    structured_ = dataset_ != "UNSTRUCTURED_GRID";
}

// POINT_DATA n / CELL_DATA n: the attributes that follow belong to points / cells.
void VtkReader::readDataSection(std::string_view kw) {
    const bool pd = iequals(kw, "POINT_DATA");
    const int64_t line = c_.tokenLine();
    const size_t n = count("number of values");
    if (pd) {
        requirePoints(kw);
        if (n != npoints_)
            c_.failAt(line, fmt::format("POINT_DATA {}, expected {} (the number of "
                                        "points)",
                                        n, npoints_));
        section_ = Section::Point;
    } else {
        if (structured_ && haveDims_) ncells_ = dims_.cellCount();
        if (n != ncells_)
            c_.failAt(line,
                      fmt::format("CELL_DATA {}, expected {} (the number of cells)", n, ncells_));
        section_ = Section::Cell;
    }
}

// Dataset-level field data (e.g. TIME): parsed and dropped.
void VtkReader::skipDatasetField() {
    c_.token("field name");
    const size_t narrays = count("number of field arrays", 100000);
    for (size_t a = 0; a < narrays; ++a) {
        const std::string an = name();
        if (an == "NULL_ARRAY") continue;
        const size_t nc = count("number of components", 1 << 20);
        const size_t nt = count("number of tuples");
        values(dataType(c_.token("data type")),
               checkedMul(nc, nt, FileLoc::at(file_, c_.tokenLine()), "field data"), scratch_,
               "field data", false);
    }
}

void VtkReader::readDimensions() {
    const int64_t line = c_.tokenLine();
    if (haveDims_)
        c_.failAt(line, "DIMENSIONS given a second time, expected one DIMENSIONS per dataset");
    const size_t ni = count("DIMENSIONS ni"), nj = count("DIMENSIONS nj"),
                 nk = count("DIMENSIONS nk");
    if (ni < 2 || nj < 2 || nk < 2)
        c_.failAt(line, fmt::format("DIMENSIONS {} {} {}: a volume needs at least 2 "
                                    "points per axis",
                                    ni, nj, nk));
    const FileLoc loc = FileLoc::at(file_, line);
    if (checkedProduct({ni, nj, nk}, loc, "DIMENSIONS") > size_t{kNoTet})
        c_.failAt(line,
                  fmt::format("DIMENSIONS {} {} {} exceed the 32-bit index range", ni, nj, nk));
    requireGridMemory(ni, nj, nk, opt_.split, 0, loc);
    dims_ = {static_cast<uint32_t>(ni), static_cast<uint32_t>(nj), static_cast<uint32_t>(nk)};
    haveDims_ = true;
    if (dataset_ == "STRUCTURED_POINTS" || dataset_ == "RECTILINEAR_GRID") {
        havePoints_ = true;
        npoints_ = dims_.pointCount();
    }
}

void VtkReader::readSpacing(std::string_view kw) {
    for (int a = 0; a < 3; ++a) {
        spacing_[a] = c_.finiteReal("spacing");
        if (spacing_[a] == 0.0)
            c_.fail(fmt::format("{} component {} is 0, expected a nonzero spacing", kw, a));
    }
}

void VtkReader::readPoints() {
    const int64_t line = c_.tokenLine();
    npoints_ = count("number of points");
    const DataType t = dataType(c_.token("data type"));
    values(t, 3 * npoints_, scratch_, "point coordinates", true);
    setPointsXyz(mesh_, scratch_);
    havePoints_ = true;
    if (haveDims_ && npoints_ != dims_.pointCount())
        c_.failAt(line, fmt::format("POINTS {}, expected {} = {} x {} x {} (DIMENSIONS)", npoints_,
                                    dims_.pointCount(), dims_.ni, dims_.nj, dims_.nk));
}

// X_COORDINATES / Y_COORDINATES / Z_COORDINATES of a RECTILINEAR_GRID.
void VtkReader::readRectilinearAxis(std::string_view kw) {
    const int axis = std::toupper(static_cast<unsigned char>(kw[0])) - 'X';
    const int64_t line = c_.tokenLine();
    const size_t n = count("number of coordinates");
    const uint32_t want = axis == 0 ? dims_.ni : axis == 1 ? dims_.nj : dims_.nk;
    if (!haveDims_ || n != want)
        c_.failAt(line, fmt::format("{} {}, expected {} (DIMENSIONS)", kw, n, want));
    values(dataType(c_.token("data type")), n, rect_[axis], std::string(kw), true);
    requireMonotonicAxis(rect_[axis], static_cast<char>('x' + axis), FileLoc::at(file_, line));
    haveRect_[axis] = true;
}

void VtkReader::readKeyword(std::string_view kw) {
    if (iequals(kw, "POINT_DATA") || iequals(kw, "CELL_DATA")) {
        readDataSection(kw);
    } else if (iequals(kw, "METADATA")) {
        skipMetadata();
    } else if (section_ != Section::Geometry) {
        readAttribute(kw, section_);
    } else if (iequals(kw, "FIELD")) {
        skipDatasetField();
    } else if (iequals(kw, "DIMENSIONS") && structured_) {
        readDimensions();
    } else if (iequals(kw, "ORIGIN") && dataset_ == "STRUCTURED_POINTS") {
        origin_ = {c_.finiteReal("ORIGIN x"), c_.finiteReal("ORIGIN y"), c_.finiteReal("ORIGIN z")};
    } else if ((iequals(kw, "SPACING") || iequals(kw, "ASPECT_RATIO")) &&
               dataset_ == "STRUCTURED_POINTS") {
        readSpacing(kw);
    } else if (iequals(kw, "POINTS") && dataset_ != "STRUCTURED_POINTS" &&
               dataset_ != "RECTILINEAR_GRID") {
        readPoints();
    } else if (dataset_ == "RECTILINEAR_GRID" &&
               (iequals(kw, "X_COORDINATES") || iequals(kw, "Y_COORDINATES") ||
                iequals(kw, "Z_COORDINATES"))) {
        readRectilinearAxis(kw);
    } else if (iequals(kw, "CELLS") && !structured_) {
        readCells();
    } else if (iequals(kw, "CELL_TYPES") && !structured_) {
        readCellTypes();
    } else {
        c_.fail(fmt::format("unexpected keyword {} in a {} dataset", quote(kw), dataset_));
    }
}

void VtkReader::buildStructured() {
    if (!haveDims_) c_.failAt(datasetLine_, dataset_ + " without DIMENSIONS");
    if (dataset_ == "STRUCTURED_GRID" && !havePoints_)
        c_.failAt(datasetLine_, "STRUCTURED_GRID without POINTS");
    if (dataset_ == "RECTILINEAR_GRID") {
        for (int a = 0; a < 3; ++a)
            if (!haveRect_[a])
                c_.failAt(datasetLine_, fmt::format("RECTILINEAR_GRID without {}_COORDINATES",
                                                    static_cast<char>('X' + a)));
        setRectilinearPoints(mesh_, rect_[0], rect_[1], rect_[2]);
    } else if (dataset_ == "STRUCTURED_POINTS") {
        setRectilinearPoints(mesh_, uniformAxis(origin_.x, spacing_.x, dims_.ni),
                             uniformAxis(origin_.y, spacing_.y, dims_.nj),
                             uniformAxis(origin_.z, spacing_.z, dims_.nk));
    }
    if (mesh_.vertexCount() != dims_.pointCount())
        c_.failAt(datasetLine_, fmt::format("{} has {} points, expected {} = {} x {} x {} "
                                            "(DIMENSIONS)",
                                            dataset_, mesh_.vertexCount(), dims_.pointCount(),
                                            dims_.ni, dims_.nj, dims_.nk));
    appendStructuredTets(mesh_, dims_, opt_.split);
}

TetMesh VtkReader::read() {
    readHeader();
    while (c_.skipSpace()) readKeyword(c_.token("keyword"));
    if (structured_) {
        buildStructured();
    } else {
        if (!havePoints_) c_.failAt(datasetLine_, "UNSTRUCTURED_GRID without POINTS");
        buildUnstructured();
    }
    if (firstScalars_ >= 0) mesh_.activeField = firstScalars_;
    report_.tetsRead = mesh_.tetCount();
    return std::move(mesh_);
}

}  // namespace

TetMesh readVtkLegacy(const std::filesystem::path& file, const LoadOptions& opt,
                      LoadReport& report) {
    checkSplit(opt.split, file.string());
    const std::string text = readFileBytes(file);
    VtkReader r(text, file, opt, report);
    return r.read();
}

}  // namespace tetrast::tetra::detail
