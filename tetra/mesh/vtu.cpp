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

#include "tetra/mesh/io_detail.h"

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

}  // namespace

TetMesh readVtu(const std::filesystem::path& file, const LoadOptions&, LoadReport& report) {
    const std::string text = readFileBytes(file);
    const std::string name = file.string();
    // Appended raw bytes may contain anything, so the XML scan stops where they begin.
    const size_t appendedTag = text.find("<AppendedData");
    const std::string_view xml = std::string_view(text).substr(
        0, appendedTag == std::string::npos ? text.size() : appendedTag);
    size_t appendedBase = std::string::npos;
    if (appendedTag != std::string::npos) {
        Scanner a(text, name);
        a.advance(appendedTag);
        Tag t;
        a.next(t);
        const auto enc = t.attr("encoding").value_or("raw");
        if (enc != "raw")
            TETRAST_UNSUPPORTED(fmt::format("{}:{}: VTU appended data with encoding '{}' (use raw)",
                                            name, t.line, enc));
        const size_t us = text.find('_', t.end);
        if (us == std::string::npos)
            a.fail("<AppendedData> without the '_' that starts the raw bytes");
        appendedBase = us + 1;
    }

    Scanner sc(xml, name);
    Tag t;
    bool big = false, header64 = false, sawFile = false, sawPiece = false;
    size_t npoints = 0, ncells = 0;
    std::string section;  // enclosing PointData / CellData / Points / Cells
    TetMesh mesh;
    std::vector<double> points;
    std::vector<int64_t> conn, offsetsRaw, types;
    bool havePoints = false, haveConn = false, haveOffsets = false, haveTypes = false;
    std::string bytes;

    auto number = [&](const Tag& tag, const char* key) -> size_t {
        const auto v = tag.attr(key);
        int64_t n;
        if (!v || !parseInteger(*v, n) || n < 0)
            sc.fail(fmt::format("<{}> needs {}=\"N\" (a count), found {}", tag.name, key,
                                v ? quote(*v) : "none"));
        return static_cast<size_t>(n);
    };

    // Reads the DataArray whose opening tag is `tag` into doubles: `count` values, or all it
    // holds with kAnyCount.
    constexpr size_t kAnyCount = SIZE_MAX;
    auto readArray = [&](const Tag& tag, size_t count, std::vector<double>& out) {
        const auto typeName = tag.attr("type");
        const ArrayType* at = nullptr;
        for (const auto& k : kArrayTypes)
            if (typeName && *typeName == k.name) at = &k;
        if (!at)
            sc.fail(fmt::format("DataArray type {}, expected Int8..UInt64, Float32 or Float64",
                                typeName ? quote(*typeName) : "missing"));
        const std::string format = tag.attr("format").value_or("ascii");
        const std::string what = "DataArray " + tag.attr("Name").value_or("(unnamed)");
        if (format == "ascii") {
            const size_t close = xml.find("</DataArray>", tag.end);
            if (close == std::string_view::npos) sc.fail("DataArray without </DataArray>");
            TextCursor c(xml.substr(0, close), name);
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
            out.resize(count);
            for (size_t i = 0; i < count; ++i) {
                if (!c.skipSpace())
                    c.failAt(c.line(),
                             fmt::format("{} ends after {} of {} values", what, i, count));
                const std::string_view tok = c.token("value");
                if (!parseReal(tok, out[i]))
                    c.fail(fmt::format("expected value {} of {} of {} (a number), found {}", i + 1,
                                       count, what, quote(tok)));
                if (!std::isfinite(out[i]))
                    c.fail(fmt::format("value {} of {} of {} is {}, expected a finite number",
                                       i + 1, count, what, quote(tok)));
            }
            if (c.skipSpace())
                c.fail(fmt::format("{} has more than the {} values expected", what, count));
            return;
        }
        const char* data = nullptr;
        size_t have = 0, at0 = 0;
        const size_t hs = header64 ? 8 : 4;
        if (format == "binary") {
            const size_t close = xml.find("</DataArray>", tag.end);
            if (close == std::string_view::npos) sc.fail("DataArray without </DataArray>");
            if (!base64Decode(xml.substr(tag.end, close - tag.end), bytes))
                sc.fail(what + ": invalid base64 data");
            if (bytes.size() < hs) sc.fail(what + ": base64 data shorter than its header");
            have = header64 ? static_cast<size_t>(load<uint64_t>(bytes.data(), big))
                            : load<uint32_t>(bytes.data(), big);
            if (have > bytes.size() - hs)
                sc.fail(fmt::format("{}: header says {} bytes, base64 holds {}", what, have,
                                    bytes.size() - hs));
            data = bytes.data() + hs;
        } else if (format == "appended") {
            if (appendedBase == std::string::npos)
                sc.fail(what + " is appended, but the file has no <AppendedData>");
            const size_t off = number(tag, "offset");
            at0 = appendedBase + off;
            if (at0 + hs > text.size())
                throw InputError(FileLoc::elem(name, "offset", static_cast<int64_t>(at0)),
                                 fmt::format("{}: appended offset {} is past the end of the file "
                                             "({} bytes)",
                                             what, off, text.size()));
            have = header64 ? static_cast<size_t>(load<uint64_t>(text.data() + at0, big))
                            : load<uint32_t>(text.data() + at0, big);
            data = text.data() + at0 + hs;
            if (have > text.size() - at0 - hs)
                throw InputError(FileLoc::elem(name, "offset", static_cast<int64_t>(at0 + hs)),
                                 fmt::format("expected {} bytes of {} at offset {}, file has {}",
                                             have, what, at0 + hs, text.size()));
        } else {
            sc.fail(fmt::format("DataArray format {}, expected ascii, binary or appended",
                                quote(format)));
        }
        if (count == kAnyCount) {
            if (have % at->size)
                sc.fail(fmt::format("{} holds {} bytes, not a whole number of {} values", what,
                                    have, at->name));
            count = have / at->size;
        }
        if (have != count * at->size)
            sc.fail(fmt::format("{} holds {} bytes, expected {} ({} values of {})", what, have,
                                count * at->size, count, at->name));
        out.resize(count);
        for (size_t i = 0; i < count; ++i) {
            out[i] = decodeValue(data + i * at->size, *at, big);
            if (!std::isfinite(out[i]))
                sc.fail(fmt::format("value {} of {} of {} is {}, expected a finite number", i + 1,
                                    count, what, out[i]));
        }
    };
    auto toInts = [](const std::vector<double>& v, std::vector<int64_t>& out) {
        out.resize(v.size());
        for (size_t i = 0; i < v.size(); ++i) out[i] = static_cast<int64_t>(v[i]);
    };

    std::vector<double> tmp;
    while (sc.next(t)) {
        if (t.closing) {
            if (t.name == section) section.clear();
            continue;
        }
        if (t.name == "VTKFile") {
            sawFile = true;
            const auto type = t.attr("type").value_or("");
            if (type != "UnstructuredGrid")
                TETRAST_UNSUPPORTED(
                    fmt::format("{}:{}: VTK XML type '{}' (only UnstructuredGrid "
                                ".vtu files are read)",
                                name, t.line, type));
            if (t.attr("compressor"))
                TETRAST_UNSUPPORTED(fmt::format("{}:{}: compressed VTU ({}); save uncompressed",
                                                name, t.line, *t.attr("compressor")));
            big = t.attr("byte_order").value_or("LittleEndian") == "BigEndian";
            header64 = t.attr("header_type").value_or("UInt32") == "UInt64";
        } else if (t.name == "Piece") {
            if (sawPiece)
                TETRAST_UNSUPPORTED(
                    fmt::format("{}:{}: VTU files with several pieces", name, t.line));
            sawPiece = true;
            npoints = number(t, "NumberOfPoints");
            ncells = number(t, "NumberOfCells");
            if (npoints > size_t{kNoTet})
                sc.fail(fmt::format("NumberOfPoints {} exceeds the 32-bit index range", npoints));
        } else if (t.name == "PointData" || t.name == "CellData" || t.name == "Points" ||
                   t.name == "Cells") {
            if (!t.selfClosing) section = t.name;
        } else if (t.name == "DataArray") {
            if (!sawPiece) sc.fail("DataArray outside a <Piece>");
            const std::string an = t.attr("Name").value_or("");
            size_t ncomp = 1;
            if (t.attr("NumberOfComponents")) ncomp = number(t, "NumberOfComponents");
            if (section == "Points") {
                if (ncomp != 3)
                    sc.fail(fmt::format("Points DataArray with {} components, expected 3", ncomp));
                readArray(t, 3 * npoints, points);
                havePoints = true;
            } else if (section == "Cells") {
                if (an == "connectivity") {
                    readArray(t, kAnyCount, tmp);  // its length follows from the offsets
                    toInts(tmp, conn);
                    haveConn = true;
                } else if (an == "offsets") {
                    readArray(t, ncells, tmp);
                    toInts(tmp, offsetsRaw);
                    haveOffsets = true;
                } else if (an == "types") {
                    readArray(t, ncells, tmp);
                    toInts(tmp, types);
                    haveTypes = true;
                } else if (an == "faces" || an == "faceoffsets") {
                    TETRAST_UNSUPPORTED(fmt::format("{}:{}: VTU polyhedron cells", name, t.line));
                }
            } else if (section == "PointData") {
                readArray(t, ncomp * npoints, tmp);
                const std::string base = an.empty() ? "scalars" : an;
                for (size_t k = 0; k < ncomp; ++k) {
                    std::vector<double> f(npoints);
                    for (size_t i = 0; i < npoints; ++i) f[i] = tmp[i * ncomp + k];
                    mesh.fields.push_back(
                        {ncomp == 1 ? base : fmt::format("{}_{}", base, k), std::move(f)});
                }
            }
            // CellData and FieldData arrays are skipped.
        }
    }
    if (!sawFile) throw InputError(FileLoc::at(name, 1), "not a VTK XML file (no <VTKFile>)");
    if (!sawPiece) throw InputError(FileLoc(name), "no <Piece> in the UnstructuredGrid");
    if (!havePoints) throw InputError(FileLoc(name), "no <Points> DataArray");
    if (!haveConn || !haveOffsets || !haveTypes)
        throw InputError(FileLoc(name), "<Cells> needs connectivity, offsets and types arrays");
    mesh.x.resize(npoints);
    mesh.y.resize(npoints);
    mesh.z.resize(npoints);
    for (size_t i = 0; i < npoints; ++i) {
        mesh.x[i] = points[3 * i];
        mesh.y[i] = points[3 * i + 1];
        mesh.z[i] = points[3 * i + 2];
    }
    std::vector<size_t> offsets(ncells + 1, 0);
    for (size_t i = 0; i < ncells; ++i) {
        const int64_t e = offsetsRaw[i];
        if (e < static_cast<int64_t>(offsets[i]) || static_cast<size_t>(e) > conn.size())
            throw InputError(FileLoc::elem(name, "cell", static_cast<int64_t>(i)),
                             fmt::format("offset {} is not in order within 0..{} (the "
                                         "connectivity length)",
                                         e, conn.size()));
        offsets[i + 1] = static_cast<size_t>(e);
    }
    if (offsets.back() != conn.size())
        throw InputError(FileLoc(name), fmt::format("the last offset {} does not match the {} "
                                                    "connectivity values",
                                                    offsets.back(), conn.size()));
    appendVtkCells(mesh, types, offsets, conn, npoints, report,
                   [&](size_t i) { return FileLoc::elem(name, "cell", static_cast<int64_t>(i)); });
    report.tetsRead = mesh.tetCount();
    return mesh;
}

}  // namespace tetrast::tetra::detail
