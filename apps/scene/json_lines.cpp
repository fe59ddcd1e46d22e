#include "apps/scene/json_lines.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace tetrast::scene {

JsonPos JsonDoc::find(const std::string& pointer) const {
    std::string p = pointer;
    while (true) {
        if (auto it = pos.find(p); it != pos.end()) return it->second;
        if (p.empty()) return {};
        const size_t slash = p.rfind('/');
        p = slash == std::string::npos ? std::string{} : p.substr(0, slash);
    }
}

std::string jsonPointerToken(std::string_view key) {
    std::string out;
    out.reserve(key.size());
    for (char c : key) {
        if (c == '~')
            out += "~0";
        else if (c == '/')
            out += "~1";
        else
            out += c;
    }
    return out;
}

namespace {

constexpr int kMaxDepth = 512;

class Parser {
  public:
    Parser(std::string_view text, const std::string& name, JsonDoc& doc)
        : s_(text), name_(name), doc_(doc) {}

    void run() {
        // A UTF-8 byte order mark is tolerated (editors on some systems write one).
        if (s_.substr(0, 3) == "\xEF\xBB\xBF") advance(3);
        skipWs();
        if (i_ >= s_.size()) fail("empty document (expected a JSON value)");
        doc_.value = value("", 0);
        skipWs();
        if (i_ < s_.size())
            fail(fmt::format("unexpected {} after the end of the JSON value", show()));
    }

  private:
    [[noreturn]] void fail(const std::string& msg) const { failAt(line_, col_, msg); }
    [[noreturn]] void failAt(int64_t line, int64_t col, const std::string& msg) const {
        throw InputError(FileLoc::at(name_, line), fmt::format("column {}: {}", col, msg));
    }

    // The character at the cursor, for messages.
    std::string show() const {
        if (i_ >= s_.size()) return "end of file";
        const unsigned char c = static_cast<unsigned char>(s_[i_]);
        if (c < 0x20 || c >= 0x7f) return fmt::format("byte 0x{:02x}", c);
        return fmt::format("'{}'", static_cast<char>(c));
    }

    void advance(size_t n = 1) {
        for (size_t k = 0; k < n && i_ < s_.size(); ++k, ++i_) {
            if (s_[i_] == '\n') {
                ++line_;
                col_ = 1;
            } else {
                ++col_;
            }
        }
    }

    void skipWs() {
        while (i_ < s_.size()) {
            const char c = s_[i_];
            if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
                advance();
            } else if (c == '/' && i_ + 1 < s_.size() && (s_[i_ + 1] == '/' || s_[i_ + 1] == '*')) {
                fail("comments are not allowed in JSON");
            } else {
                break;
            }
        }
    }

    bool literal(std::string_view word) {
        if (s_.substr(i_, word.size()) != word) return false;
        advance(word.size());
        return true;
    }

    nlohmann::json value(const std::string& ptr, int depth) {
        if (depth > kMaxDepth) fail(fmt::format("nesting deeper than {} levels", kMaxDepth));
        if (!doc_.pos.count(ptr)) doc_.pos[ptr] = {line_, col_};
        if (i_ >= s_.size()) fail("unexpected end of file (expected a value)");
        const char c = s_[i_];
        if (c == '{') return object(ptr, depth);
        if (c == '[') return array(ptr, depth);
        if (c == '"') return string();
        if (c == '-' || (c >= '0' && c <= '9')) return number();
        if (literal("true")) return true;
        if (literal("false")) return false;
        if (literal("null")) return nullptr;
        if (literal("NaN") || literal("Infinity")) fail("NaN and Infinity are not JSON numbers");
        if (c == '\'') fail("strings must use double quotes");
        fail(
            fmt::format("unexpected {} (expected a value: object, array, string, number, "
                        "true, false or null)",
                        show()));
    }

    // The members of an object or the elements of an array: `open` consumed, then items
    // separated by ',' until `close`; item() parses one (after the white space before it).
    // `what` names the container in messages ("an object", "an array").
    template <class Item>
    void members(char close, const char* what, Item item) {
        advance();  // '{' or '['
        skipWs();
        if (i_ < s_.size() && s_[i_] == close) {
            advance();
            return;
        }
        auto eof = [&] {
            fail(fmt::format("unexpected end of file inside {} (missing '{}')", what, close));
        };
        while (true) {
            skipWs();
            if (i_ >= s_.size()) eof();
            if (s_[i_] == close) fail(fmt::format("trailing comma before '{}'", close));
            item();
            skipWs();
            if (i_ >= s_.size()) eof();
            if (s_[i_] == ',') {
                advance();
                continue;
            }
            if (s_[i_] == close) {
                advance();
                return;
            }
            fail(fmt::format("expected ',' or '{}' in {}, got {}", close, what, show()));
        }
    }

    nlohmann::json object(const std::string& ptr, int depth) {
        nlohmann::json obj = nlohmann::json::object();
        members('}', "an object", [&] {
            if (s_[i_] != '"') fail(fmt::format("expected a double-quoted key, got {}", show()));
            const JsonPos keyPos{line_, col_};
            std::string key = string().get<std::string>();
            if (obj.contains(key))
                failAt(keyPos.line, keyPos.column, fmt::format("duplicate key '{}'", key));
            const std::string child = ptr + "/" + jsonPointerToken(key);
            doc_.pos[child] = keyPos;
            skipWs();
            if (i_ >= s_.size() || s_[i_] != ':')
                fail(fmt::format("expected ':' after key '{}', got {}", key, show()));
            advance();
            skipWs();
            obj[key] = value(child, depth + 1);
        });
        return obj;
    }

    nlohmann::json array(const std::string& ptr, int depth) {
        nlohmann::json arr = nlohmann::json::array();
        members(']', "an array",
                [&] { arr.push_back(value(ptr + "/" + std::to_string(arr.size()), depth + 1)); });
        return arr;
    }

    static void appendUtf8(std::string& out, uint32_t cp) {
        if (cp < 0x80) {
            out += static_cast<char>(cp);
        } else if (cp < 0x800) {
            out += static_cast<char>(0xC0 | (cp >> 6));
            out += static_cast<char>(0x80 | (cp & 0x3F));
        } else if (cp < 0x10000) {
            out += static_cast<char>(0xE0 | (cp >> 12));
            out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (cp & 0x3F));
        } else {
            out += static_cast<char>(0xF0 | (cp >> 18));
            out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
            out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (cp & 0x3F));
        }
    }

    uint32_t hex4() {
        uint32_t v = 0;
        for (int k = 0; k < 4; ++k) {
            if (i_ >= s_.size()) fail("unexpected end of file in a \\u escape");
            const char c = s_[i_];
            uint32_t d;
            if (c >= '0' && c <= '9')
                d = static_cast<uint32_t>(c - '0');
            else if (c >= 'a' && c <= 'f')
                d = static_cast<uint32_t>(c - 'a' + 10);
            else if (c >= 'A' && c <= 'F')
                d = static_cast<uint32_t>(c - 'A' + 10);
            else
                fail(fmt::format("bad hex digit {} in a \\u escape", show()));
            v = v * 16 + d;
            advance();
        }
        return v;
    }

    // Length of the valid UTF-8 sequence starting at i_, or 0.
    size_t utf8Length() const {
        auto byte = [&](size_t k) {
            return i_ + k < s_.size() ? static_cast<unsigned char>(s_[i_ + k]) : 0u;
        };
        const unsigned c = byte(0);
        auto cont = [&](size_t k) { return (byte(k) & 0xC0u) == 0x80u; };
        if (c >= 0xC2 && c <= 0xDF) return cont(1) ? 2 : 0;
        if (c >= 0xE0 && c <= 0xEF) {
            if (!cont(1) || !cont(2)) return 0;
            if (c == 0xE0 && byte(1) < 0xA0) return 0;   // overlong
            if (c == 0xED && byte(1) >= 0xA0) return 0;  // surrogate
            return 3;
        }
        if (c >= 0xF0 && c <= 0xF4) {
            if (!cont(1) || !cont(2) || !cont(3)) return 0;
            if (c == 0xF0 && byte(1) < 0x90) return 0;
            if (c == 0xF4 && byte(1) >= 0x90) return 0;
            return 4;
        }
        return 0;
    }

    nlohmann::json string() {
        const JsonPos start{line_, col_};
        advance();  // '"'
        std::string out;
        while (true) {
            if (i_ >= s_.size())
                failAt(start.line, start.column, "unterminated string (missing closing '\"')");
            const unsigned char c = static_cast<unsigned char>(s_[i_]);
            if (c == '"') {
                advance();
                return out;
            }
            if (c == '\n') failAt(start.line, start.column, "unterminated string (newline inside)");
            if (c < 0x20) fail(fmt::format("control character 0x{:02x} inside a string", c));
            if (c == '\\') {
                advance();
                if (i_ >= s_.size()) fail("unexpected end of file in an escape");
                const char e = s_[i_];
                advance();
                switch (e) {
                    case '"':
                        out += '"';
                        break;
                    case '\\':
                        out += '\\';
                        break;
                    case '/':
                        out += '/';
                        break;
                    case 'b':
                        out += '\b';
                        break;
                    case 'f':
                        out += '\f';
                        break;
                    case 'n':
                        out += '\n';
                        break;
                    case 'r':
                        out += '\r';
                        break;
                    case 't':
                        out += '\t';
                        break;
                    case 'u': {
                        uint32_t cp = hex4();
                        if (cp >= 0xD800 && cp <= 0xDBFF) {
                            if (s_.substr(i_, 2) != "\\u")
                                fail("unpaired UTF-16 surrogate in \\u escape");
                            advance(2);
                            const uint32_t lo = hex4();
                            if (lo < 0xDC00 || lo > 0xDFFF)
                                fail("bad UTF-16 low surrogate in \\u escape");
                            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
                        } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
                            fail("unpaired UTF-16 surrogate in \\u escape");
                        }
                        appendUtf8(out, cp);
                        break;
                    }
                    default:
                        fail(fmt::format("invalid escape '\\{}' in a string", e));
                }
                continue;
            }
            if (c < 0x80) {
                out += static_cast<char>(c);
                advance();
                continue;
            }
            const size_t n = utf8Length();
            if (n == 0) fail(fmt::format("invalid UTF-8 byte 0x{:02x} in a string", c));
            out.append(s_.substr(i_, n));
            i_ += n;  // one column per code point
            ++col_;
        }
    }

    nlohmann::json number() {
        const size_t start = i_;
        const JsonPos startPos{line_, col_};
        size_t k = i_;
        auto digit = [&](size_t p) { return p < s_.size() && s_[p] >= '0' && s_[p] <= '9'; };
        bool isInt = true;
        if (s_[k] == '-') ++k;
        if (!digit(k)) failAt(startPos.line, startPos.column, "bad number: expected a digit");
        if (s_[k] == '0' && digit(k + 1))
            failAt(startPos.line, startPos.column, "bad number: leading zeros are not allowed");
        while (digit(k)) ++k;
        if (k < s_.size() && s_[k] == '.') {
            isInt = false;
            ++k;
            if (!digit(k))
                failAt(startPos.line, startPos.column, "bad number: expected a digit after '.'");
            while (digit(k)) ++k;
        }
        if (k < s_.size() && (s_[k] == 'e' || s_[k] == 'E')) {
            isInt = false;
            ++k;
            if (k < s_.size() && (s_[k] == '+' || s_[k] == '-')) ++k;
            if (!digit(k))
                failAt(startPos.line, startPos.column,
                       "bad number: expected a digit in the exponent");
            while (digit(k)) ++k;
        }
        const std::string_view tok = s_.substr(start, k - start);
        advance(k - start);
        if (isInt) {
            if (tok[0] == '-') {
                int64_t v = 0;
                auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
                if (ec == std::errc() && p == tok.data() + tok.size()) return v;
            } else {
                uint64_t v = 0;
                auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
                if (ec == std::errc() && p == tok.data() + tok.size()) {
                    if (v <= static_cast<uint64_t>(std::numeric_limits<int64_t>::max()))
                        return static_cast<int64_t>(v);
                    return v;
                }
            }
            // Too large for 64 bits: fall through to a double.
        }
        double d = 0.0;
        auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), d);
        if (ec == std::errc::result_out_of_range) {
            // from_chars leaves d untouched; strtod tells overflow (±HUGE_VAL) from underflow.
            d = std::strtod(std::string(tok).c_str(), nullptr);
        }
        if (p != tok.data() + tok.size())
            failAt(startPos.line, startPos.column, fmt::format("bad number '{}'", tok));
        if (!std::isfinite(d))
            failAt(startPos.line, startPos.column,
                   fmt::format("number {} is out of the double range", tok));
        return d;
    }

    std::string_view s_;
    const std::string& name_;
    JsonDoc& doc_;
    size_t i_ = 0;
    int64_t line_ = 1, col_ = 1;
};

}  // namespace

JsonDoc parseJsonWithPositions(std::string_view text, const std::string& name) {
    JsonDoc doc;
    Parser(text, name, doc).run();
    return doc;
}

}  // namespace tetrast::scene
