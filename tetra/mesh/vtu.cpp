// VTK XML UnstructuredGrid reader (.vtu; "VTK File Formats", XML formats): one Piece,
// DataArrays in format="ascii", "binary" (base64, with a UInt32/UInt64 byte-count header)
// or "appended" with <AppendedData encoding="raw">, in either byte_order. Point DataArrays
// become fields (one per component: "name" or "name_k"); CellData is skipped. Cells are
// handled as in the legacy reader (detail::appendVtkCells). Compressed files, appended
// base64, several pieces and other dataset types are unsupported.
//
// The XML is scanned, not fully parsed: tags, attributes with quoted values, comments and
// the <?xml?> declaration; that is all VTK writes.
#include <fmt/format.h>

#include <cmath>
#include <optional>

#include "core/limits.h"
#include "tetra/mesh/io_detail.h"
#include "tetra/mesh/points.h"

namespace tetrast::tetra::detail {

namespace {

struct Tag {
    std::string name;
    std::vector<std::pair<std::string, std::string>> attrs;
    bool closing = false, selfClosing = false;
    size_t end = 0;  // just past '>'
    int64_t line = 1;
    std::optional<std::string> attr(std::string_view n) const {
        for (const auto& [k, v] : attrs)
            if (k == n) return v;
        return std::nullopt;
    }
};

class Scanner {
  public:
    Scanner(std::string_view text, std::string file) : s_(text), file_(std::move(file)) {}

    // The next tag at or after the current position; false at the end.
    bool next(Tag& t) {
        while (true) {
            const size_t lt = s_.find('<', pos_);
            if (lt == std::string_view::npos) return false;
            advance(lt);
            if (s_.substr(pos_, 4) == "<!--") {
                const size_t e = s_.find("-->", pos_);
                if (e == std::string_view::npos) fail("unterminated comment");
                advance(e + 3);
                continue;
            }
            if (s_.substr(pos_, 2) == "<?") {
                const size_t e = s_.find("?>", pos_);
                if (e == std::string_view::npos) fail("unterminated <? ... ?>");
                advance(e + 2);
                continue;
            }
            break;
        }
        t = Tag{};
        t.line = line_;
        size_t p = pos_ + 1;
        if (p < s_.size() && s_[p] == '/') {
            t.closing = true;
            ++p;
        }
        auto isName = [](char c) {
            return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':' ||
                   c == '-' || c == '.';
        };
        const size_t nb = p;
        while (p < s_.size() && isName(s_[p])) ++p;
        t.name = std::string(s_.substr(nb, p - nb));
        if (t.name.empty()) fail("expected a tag name after '<'");
        while (true) {
            while (p < s_.size() && std::isspace(static_cast<unsigned char>(s_[p]))) ++p;
            if (p >= s_.size()) fail(fmt::format("unterminated <{}> tag", t.name));
            if (s_[p] == '>') {
                ++p;
                break;
            }
            if (s_[p] == '/' && p + 1 < s_.size() && s_[p + 1] == '>') {
                t.selfClosing = true;
                p += 2;
                break;
            }
            const size_t kb = p;
            while (p < s_.size() && isName(s_[p])) ++p;
            if (kb == p)
                fail(fmt::format("bad character {} in <{}>", quote(s_.substr(p, 1)), t.name));
            std::string key(s_.substr(kb, p - kb));
            while (p < s_.size() && std::isspace(static_cast<unsigned char>(s_[p]))) ++p;
            if (p >= s_.size() || s_[p] != '=')
                fail(fmt::format("attribute {} of <{}> has no value", key, t.name));
            ++p;
            while (p < s_.size() && std::isspace(static_cast<unsigned char>(s_[p]))) ++p;
            if (p >= s_.size() || (s_[p] != '"' && s_[p] != '\''))
                fail(fmt::format("attribute {} of <{}>: expected a quoted value", key, t.name));
            const char q = s_[p++];
            const size_t ve = s_.find(q, p);
            if (ve == std::string_view::npos) fail("unterminated attribute value");
            t.attrs.emplace_back(std::move(key), std::string(s_.substr(p, ve - p)));
            p = ve + 1;
        }
        advance(p);
        t.end = p;
        return true;
    }

    // Moves to `p`, counting lines.
    void advance(size_t p) {
        line_ += std::count(s_.begin() + static_cast<std::ptrdiff_t>(pos_),
                            s_.begin() + static_cast<std::ptrdiff_t>(p), '\n');
        pos_ = p;
    }
    size_t pos() const { return pos_; }
    int64_t line() const { return line_; }
    [[noreturn]] void fail(const std::string& msg) const {
        throw InputError(FileLoc::at(file_, line_), msg);
    }

  private:
    std::string_view s_;
    std::string file_;
    size_t pos_ = 0;
    int64_t line_ = 1;
};

struct ArrayType {
    const char* name;
    size_t size;
    bool isFloat, isSigned;
};
constexpr ArrayType kArrayTypes[] = {
    {"Int8", 1, false, true},    {"UInt8", 1, false, false},  {"Int16", 2, false, true},
    {"UInt16", 2, false, false}, {"Int32", 4, false, true},   {"UInt32", 4, false, false},
    {"Int64", 8, false, true},   {"UInt64", 8, false, false}, {"Float32", 4, true, true},
    {"Float64", 8, true, true},
};

double decodeValue(const char* p, const ArrayType& t, bool big) {
    if (t.isFloat)
        return t.size == 4 ? static_cast<double>(load<float>(p, big)) : load<double>(p, big);
    switch (t.size) {
        case 1:
            return t.isSigned ? static_cast<double>(static_cast<signed char>(*p))
                              : static_cast<double>(static_cast<unsigned char>(*p));
        case 2:
            return t.isSigned ? static_cast<double>(load<int16_t>(p, big))
                              : static_cast<double>(load<uint16_t>(p, big));
        case 4:
            return t.isSigned ? static_cast<double>(load<int32_t>(p, big))
                              : static_cast<double>(load<uint32_t>(p, big));
        default:
            return t.isSigned ? static_cast<double>(load<int64_t>(p, big))
                              : static_cast<double>(load<uint64_t>(p, big));
    }
}

bool base64Decode(std::string_view in, std::string& out) {
    auto val = [](char c) -> int {
        if (c >= 'A' && c <= 'Z') return c - 'A';
        if (c >= 'a' && c <= 'z') return c - 'a' + 26;
        if (c >= '0' && c <= '9') return c - '0' + 52;
        if (c == '+') return 62;
        if (c == '/') return 63;
        return -1;
    };
    out.clear();
    uint32_t acc = 0;
    int bits = 0;
    for (char c : in) {
        if (std::isspace(static_cast<unsigned char>(c)) || c == '=') continue;
        const int v = val(c);
        if (v < 0) return false;
        acc = (acc << 6) | static_cast<uint32_t>(v);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out += static_cast<char>((acc >> bits) & 0xFFu);
        }
    }
    return true;
}

// The byte payload of one binary or appended DataArray: `have` bytes at `data`.
struct RawArray {
    const char* data = nullptr;
    size_t have = 0;
};

// One .vtu read: the XML scan (which stops where <AppendedData> begins, as the raw bytes
// after it may contain anything), the arrays gathered from the tags, and the assembly of
// the mesh from them.
class VtuReader {
  public:
    VtuReader(std::string text, std::string name)
        : text_(std::move(text)),
          name_(std::move(name)),
          appendedTag_(text_.find("<AppendedData")),
          xml_(std::string_view(text_).substr(
              0, appendedTag_ == std::string::npos ? text_.size() : appendedTag_)),
          sc_(xml_, name_) {}

    TetMesh read(LoadReport& report);

  private:
    static constexpr size_t kAnyCount = SIZE_MAX;
    static constexpr size_t kMaxComponents = size_t{1} << 20;  // VTK itself stores an int

    void findAppendedData();
    size_t number(const Tag& tag, const char* key);
    // Reads the DataArray whose opening tag is `tag` into doubles: `count` values, or all it
    // holds with kAnyCount.
    void readArray(const Tag& tag, size_t count, std::vector<double>& out);
    void readAsciiArray(const Tag& tag, size_t count, std::vector<double>& out,
                        const std::string& what);
    RawArray base64Array(const Tag& tag, const std::string& what);
    RawArray appendedArray(const Tag& tag, const std::string& what);
    void onVtkFile(const Tag& t);
    void onPiece(const Tag& t);
    void onDataArray(const Tag& t);
    std::vector<size_t> cellOffsets() const;

    const std::string text_;
    const std::string name_;
    const size_t appendedTag_;
    const std::string_view xml_;
    Scanner sc_;
    size_t appendedBase_ = std::string::npos;  // first raw byte of <AppendedData>
    bool big_ = false, header64_ = false, sawFile_ = false, sawPiece_ = false;
    size_t npoints_ = 0, ncells_ = 0;
    std::string section_;  // enclosing PointData / CellData / Points / Cells
    TetMesh mesh_;
    std::vector<double> points_;
    std::vector<int64_t> conn_, offsetsRaw_, types_;
    bool havePoints_ = false, haveConn_ = false, haveOffsets_ = false, haveTypes_ = false;
    std::string bytes_;        // decoded base64 of the current array
    std::vector<double> tmp_;  // values of the current array
};

void VtuReader::findAppendedData() {
    if (appendedTag_ == std::string::npos) return;
    Scanner a(text_, name_);
    a.advance(appendedTag_);
    Tag t;
    a.next(t);
    const auto enc = t.attr("encoding").value_or("raw");
    if (enc != "raw")
        TETRAST_UNSUPPORTED_AT(FileLoc::at(name_, t.line),
                               fmt::format("VTU appended data with encoding '{}' (use raw)", enc));
    const size_t us = text_.find('_', t.end);
    if (us == std::string::npos) a.fail("<AppendedData> without the '_' that starts the raw bytes");
    appendedBase_ = us + 1;
}

size_t VtuReader::number(const Tag& tag, const char* key) {
    const auto v = tag.attr(key);
    int64_t n;
    if (!v || !parseInteger(*v, n) || n < 0)
        sc_.fail(fmt::format("<{}> needs {}=\"N\" (a count), found {}", tag.name, key,
                             v ? quote(*v) : "none"));
    return static_cast<size_t>(n);
}

void VtuReader::readAsciiArray(const Tag& tag, size_t count, std::vector<double>& out,
                               const std::string& what) {
    const size_t close = xml_.find("</DataArray>", tag.end);
    if (close == std::string_view::npos) sc_.fail("DataArray without </DataArray>");
    TextCursor c(xml_.substr(0, close), name_);
    c.seek(tag.end, tag.line);
    if (count == kAnyCount) {
        count = 0;
        TextCursor probe = c;
        while (probe.skipSpace()) {
            probe.token("value");
            ++count;
        }
    }
    c.requireRoom(count, 2, "values of " + what);
    requireMemory(count, sizeof(double), FileLoc::at(name_, tag.line), what);
    out.resize(count);
    for (size_t i = 0; i < count; ++i) {
        if (!c.skipSpace())
            c.failAt(c.line(), fmt::format("{} ends after {} of {} values", what, i, count));
        const std::string_view tok = c.token("value");
        if (!parseReal(tok, out[i]))
            c.fail(fmt::format("expected value {} of {} of {} (a number), found {}", i + 1, count,
                               what, quote(tok)));
        if (!std::isfinite(out[i]))
            c.fail(fmt::format("value {} of {} of {} is {}, expected a finite number", i + 1, count,
                               what, quote(tok)));
    }
    if (c.skipSpace()) c.fail(fmt::format("{} has more than the {} values expected", what, count));
}

RawArray VtuReader::base64Array(const Tag& tag, const std::string& what) {
    const size_t hs = header64_ ? 8 : 4;
    const size_t close = xml_.find("</DataArray>", tag.end);
    if (close == std::string_view::npos) sc_.fail("DataArray without </DataArray>");
    if (!base64Decode(xml_.substr(tag.end, close - tag.end), bytes_))
        sc_.fail(what + ": invalid base64 data");
    if (bytes_.size() < hs) sc_.fail(what + ": base64 data shorter than its header");
    const size_t have = header64_ ? static_cast<size_t>(load<uint64_t>(bytes_.data(), big_))
                                  : load<uint32_t>(bytes_.data(), big_);
    if (have > bytes_.size() - hs)
        sc_.fail(fmt::format("{}: header says {} bytes, base64 holds {}", what, have,
                             bytes_.size() - hs));
    return {bytes_.data() + hs, have};
}

RawArray VtuReader::appendedArray(const Tag& tag, const std::string& what) {
    const size_t hs = header64_ ? 8 : 4;
    if (appendedBase_ == std::string::npos)
        sc_.fail(what + " is appended, but the file has no <AppendedData>");
    const size_t off = number(tag, "offset");
    const size_t at0 = appendedBase_ + off;
    if (at0 + hs > text_.size())
        throw InputError(FileLoc::elem(name_, "offset", static_cast<int64_t>(at0)),
                         fmt::format("{}: appended offset {} is past the end of the file "
                                     "({} bytes)",
                                     what, off, text_.size()));
    const size_t have = header64_ ? static_cast<size_t>(load<uint64_t>(text_.data() + at0, big_))
                                  : load<uint32_t>(text_.data() + at0, big_);
    if (have > text_.size() - at0 - hs)
        throw InputError(FileLoc::elem(name_, "offset", static_cast<int64_t>(at0 + hs)),
                         fmt::format("expected {} bytes of {} at offset {}, file has {}", have,
                                     what, at0 + hs, text_.size()));
    return {text_.data() + at0 + hs, have};
}

void VtuReader::readArray(const Tag& tag, size_t count, std::vector<double>& out) {
    const auto typeName = tag.attr("type");
    const ArrayType* at = nullptr;
    for (const auto& k : kArrayTypes)
        if (typeName && *typeName == k.name) at = &k;
    if (!at)
        sc_.fail(fmt::format("DataArray type {}, expected Int8..UInt64, Float32 or Float64",
                             typeName ? quote(*typeName) : "missing"));
    const std::string format = tag.attr("format").value_or("ascii");
    const std::string what = "DataArray " + tag.attr("Name").value_or("(unnamed)");
    if (format == "ascii") return readAsciiArray(tag, count, out, what);
    RawArray raw;
    if (format == "binary")
        raw = base64Array(tag, what);
    else if (format == "appended")
        raw = appendedArray(tag, what);
    else
        sc_.fail(
            fmt::format("DataArray format {}, expected ascii, binary or appended", quote(format)));
    if (count == kAnyCount) {
        if (raw.have % at->size)
            sc_.fail(fmt::format("{} holds {} bytes, not a whole number of {} values", what,
                                 raw.have, at->name));
        count = raw.have / at->size;
    }
    const size_t bytes = checkedMul(count, at->size, FileLoc::at(name_, tag.line), what);
    if (raw.have != bytes)
        sc_.fail(fmt::format("{} holds {} bytes, expected {} ({} values of {})", what, raw.have,
                             bytes, count, at->name));
    out.resize(count);
    for (size_t i = 0; i < count; ++i) {
        out[i] = decodeValue(raw.data + i * at->size, *at, big_);
        if (!std::isfinite(out[i]))
            sc_.fail(fmt::format("value {} of {} of {} is {}, expected a finite number", i + 1,
                                 count, what, out[i]));
    }
}

void VtuReader::onVtkFile(const Tag& t) {
    sawFile_ = true;
    const auto type = t.attr("type").value_or("");
    if (type != "UnstructuredGrid")
        TETRAST_UNSUPPORTED_AT(
            FileLoc::at(name_, t.line),
            fmt::format("VTK XML type '{}' (only UnstructuredGrid .vtu files are read)", type));
    if (t.attr("compressor"))
        TETRAST_UNSUPPORTED_AT(
            FileLoc::at(name_, t.line),
            fmt::format("compressed VTU ({}); save uncompressed", *t.attr("compressor")));
    big_ = t.attr("byte_order").value_or("LittleEndian") == "BigEndian";
    header64_ = t.attr("header_type").value_or("UInt32") == "UInt64";
}

void VtuReader::onPiece(const Tag& t) {
    if (sawPiece_)
        TETRAST_UNSUPPORTED_AT(FileLoc::at(name_, t.line), "VTU files with several pieces");
    sawPiece_ = true;
    npoints_ = number(t, "NumberOfPoints");
    ncells_ = number(t, "NumberOfCells");
    if (npoints_ > size_t{kNoTet})
        sc_.fail(fmt::format("NumberOfPoints {} exceeds the 32-bit index range", npoints_));
}

void VtuReader::onDataArray(const Tag& t) {
    // Integer arrays: a fractional or out-of-range value is an error, not truncated.
    auto toInts = [&](const std::vector<double>& v, std::vector<int64_t>& out) {
        out.resize(v.size());
        for (size_t i = 0; i < v.size(); ++i) {
            if (!(std::trunc(v[i]) == v[i] && std::abs(v[i]) <= 0x1p53))
                sc_.fail(fmt::format("DataArray {} value {} is {}, expected an integer",
                                     quote(t.attr("Name").value_or("")), i + 1, v[i]));
            out[i] = static_cast<int64_t>(v[i]);
        }
    };
    if (!sawPiece_) sc_.fail("DataArray outside a <Piece>");
    const std::string an = t.attr("Name").value_or("");
    size_t ncomp = 1;
    if (t.attr("NumberOfComponents")) ncomp = number(t, "NumberOfComponents");
    if (ncomp < 1 || ncomp > kMaxComponents)
        sc_.fail(fmt::format("NumberOfComponents {}, expected 1..{}", ncomp, kMaxComponents));
    if (section_ == "Points") {
        if (ncomp != 3)
            sc_.fail(fmt::format("Points DataArray with {} components, expected 3", ncomp));
        readArray(t, 3 * npoints_, points_);
        havePoints_ = true;
    } else if (section_ == "Cells") {
        if (an == "connectivity") {
            readArray(t, kAnyCount, tmp_);  // its length follows from the offsets
            toInts(tmp_, conn_);
            haveConn_ = true;
        } else if (an == "offsets") {
            readArray(t, ncells_, tmp_);
            toInts(tmp_, offsetsRaw_);
            haveOffsets_ = true;
        } else if (an == "types") {
            readArray(t, ncells_, tmp_);
            toInts(tmp_, types_);
            haveTypes_ = true;
        } else if (an == "faces" || an == "faceoffsets") {
            TETRAST_UNSUPPORTED_AT(FileLoc::at(name_, t.line), "VTU polyhedron cells");
        }
    } else if (section_ == "PointData") {
        readArray(t, checkedMul(ncomp, npoints_, FileLoc::at(name_, t.line), "point data"), tmp_);
        appendComponentFields(mesh_, an.empty() ? "scalars" : an, ncomp, npoints_, tmp_);
    }
    // CellData and FieldData arrays are skipped.
}

// The cell offsets with a leading 0, checked to rise within the connectivity.
std::vector<size_t> VtuReader::cellOffsets() const {
    std::vector<size_t> offsets(ncells_ + 1, 0);
    for (size_t i = 0; i < ncells_; ++i) {
        const int64_t e = offsetsRaw_[i];
        if (e < static_cast<int64_t>(offsets[i]) || static_cast<size_t>(e) > conn_.size())
            throw InputError(FileLoc::elem(name_, "cell", static_cast<int64_t>(i)),
                             fmt::format("offset {} is not in order within 0..{} (the "
                                         "connectivity length)",
                                         e, conn_.size()));
        offsets[i + 1] = static_cast<size_t>(e);
    }
    if (offsets.back() != conn_.size())
        throw InputError(FileLoc(name_), fmt::format("the last offset {} does not match the {} "
                                                     "connectivity values",
                                                     offsets.back(), conn_.size()));
    return offsets;
}

TetMesh VtuReader::read(LoadReport& report) {
    findAppendedData();
    Tag t;
    while (sc_.next(t)) {
        if (t.closing) {
            if (t.name == section_) section_.clear();
        } else if (t.name == "VTKFile") {
            onVtkFile(t);
        } else if (t.name == "Piece") {
            onPiece(t);
        } else if (t.name == "PointData" || t.name == "CellData" || t.name == "Points" ||
                   t.name == "Cells") {
            if (!t.selfClosing) section_ = t.name;
        } else if (t.name == "DataArray") {
            onDataArray(t);
        }
    }
    if (!sawFile_) throw InputError(FileLoc::at(name_, 1), "not a VTK XML file (no <VTKFile>)");
    if (!sawPiece_) throw InputError(FileLoc(name_), "no <Piece> in the UnstructuredGrid");
    if (!havePoints_) throw InputError(FileLoc(name_), "no <Points> DataArray");
    if (!haveConn_ || !haveOffsets_ || !haveTypes_)
        throw InputError(FileLoc(name_), "<Cells> needs connectivity, offsets and types arrays");
    setPointsXyz(mesh_, points_);
    const std::vector<size_t> offsets = cellOffsets();
    appendVtkCells(mesh_, types_, offsets, conn_, npoints_, report,
                   [&](size_t i) { return FileLoc::elem(name_, "cell", static_cast<int64_t>(i)); });
    report.tetsRead = mesh_.tetCount();
    return std::move(mesh_);
}

}  // namespace

TetMesh readVtu(const std::filesystem::path& file, const LoadOptions&, LoadReport& report) {
    VtuReader r(readFileBytes(file), file.string());
    return r.read(report);
}

}  // namespace tetrast::tetra::detail
