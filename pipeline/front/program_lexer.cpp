// Tokenizer for the GPU program assemblers (see program_lexer.h).
#include "pipeline/front/program_lexer.h"

#include <fmt/format.h>

namespace tetrast::pipeline {
namespace {

bool isIdentStart(char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' || c == '$';
}
bool isDigit(char c) { return c >= '0' && c <= '9'; }

}  // namespace

ProgramError::ProgramError(const std::string& file, int64_t position, int line, int column,
                           std::string token, const std::string& message)
    : InputError(FileLoc::at(file.empty() ? std::string("<program>") : file, line),
                 token.empty() ? fmt::format("column {}: {}", column, message)
                               : fmt::format("column {}: {} (at '{}')", column, message, token)),
      position_(position),
      line_(line),
      column_(column),
      token_(std::move(token)),
      reason_(message) {}

std::string describe(const Token& t) {
    return t.kind == TokenKind::EndOfInput ? std::string("end of input") : std::string(t.text);
}

ProgramLexer::ProgramLexer(std::string_view source, std::string fileName, size_t start)
    : source_(source), file_(std::move(fileName)), pos_(start) {
    // Line/column bookkeeping for the skipped header.
    for (size_t i = 0; i < start && i < source_.size(); ++i) {
        if (source_[i] == '\n') {
            ++line_;
            lineStart_ = i + 1;
        }
    }
    current_ = scan();
}

Token ProgramLexer::scan() {
    // Skip whitespace and comments.
    for (;;) {
        if (pos_ >= source_.size()) break;
        const char c = source_[pos_];
        if (c == '\n') {
            ++pos_;
            ++line_;
            lineStart_ = pos_;
        } else if (c == ' ' || c == '\t' || c == '\r') {
            ++pos_;
        } else if (c == '#') {
            while (pos_ < source_.size() && source_[pos_] != '\n') ++pos_;
        } else {
            break;
        }
    }
    Token t;
    t.offset = static_cast<int64_t>(pos_);
    t.line = line_;
    t.column = static_cast<int>(pos_ - lineStart_) + 1;
    if (pos_ >= source_.size()) {
        t.kind = TokenKind::EndOfInput;
        t.text = source_.substr(source_.size());
        return t;
    }
    const size_t begin = pos_;
    const char c = source_[pos_];
    auto at = [&](size_t i) { return i < source_.size() ? source_[i] : '\0'; };
    if (isIdentStart(c)) {
        while (pos_ < source_.size() && (isIdentStart(source_[pos_]) || isDigit(source_[pos_])))
            ++pos_;
        t.kind = TokenKind::Identifier;
    } else if (isDigit(c) ||
               (c == '.' && isDigit(at(pos_ + 1)) && (pos_ == 0 || source_[pos_ - 1] != '.'))) {
        while (isDigit(at(pos_))) ++pos_;
        // A '.' belongs to the number unless it starts ".." (a range) or a swizzle letter.
        if (at(pos_) == '.' && at(pos_ + 1) != '.' && !isIdentStart(at(pos_ + 1))) {
            ++pos_;
            while (isDigit(at(pos_))) ++pos_;
        }
        if ((at(pos_) == 'e' || at(pos_) == 'E') &&
            (isDigit(at(pos_ + 1)) ||
             ((at(pos_ + 1) == '+' || at(pos_ + 1) == '-') && isDigit(at(pos_ + 2))))) {
            pos_ += 2;
            while (isDigit(at(pos_))) ++pos_;
        }
        t.kind = TokenKind::Number;
    } else {
        ++pos_;
        t.kind = TokenKind::Punct;
    }
    t.text = source_.substr(begin, pos_ - begin);
    return t;
}

Token ProgramLexer::next() {
    Token t = current_;
    if (t.kind != TokenKind::EndOfInput) current_ = scan();
    return t;
}

bool ProgramLexer::accept(char punct) {
    if (!current_.is(punct)) return false;
    next();
    return true;
}

bool ProgramLexer::accept(std::string_view ident) {
    if (!current_.is(ident)) return false;
    next();
    return true;
}

Token ProgramLexer::expect(char punct, std::string_view what) {
    if (!current_.is(punct)) fail(current_, fmt::format("expected {}", what));
    return next();
}

Token ProgramLexer::expectIdentifier(std::string_view what) {
    if (current_.kind != TokenKind::Identifier) fail(current_, fmt::format("expected {}", what));
    return next();
}

void ProgramLexer::fail(const Token& at, const std::string& message) const {
    throw ProgramError(file_, at.offset, at.line, at.column, describe(at), message);
}

void ProgramLexer::failAtEnd(const Token& near, const std::string& message) const {
    throw ProgramError(file_, static_cast<int64_t>(source_.size()), near.line, near.column,
                       describe(near), message);
}

size_t blankCComments(std::string& s) {
    size_t i = 0;
    while (i + 1 < s.size()) {
        if (s[i] == '/' && s[i + 1] == '/') {
            while (i < s.size() && s[i] != '\n') s[i++] = ' ';
        } else if (s[i] == '/' && s[i + 1] == '*') {
            const size_t start = i;
            s[i++] = ' ';
            s[i++] = ' ';
            for (;;) {
                if (i >= s.size()) return start;
                if (s[i] == '*' && i + 1 < s.size() && s[i + 1] == '/') {
                    s[i++] = ' ';
                    s[i++] = ' ';
                    break;
                }
                if (s[i] != '\n') s[i] = ' ';
                ++i;
            }
        } else {
            ++i;
        }
    }
    return std::string::npos;
}

void failUnterminatedComment(std::string_view text, size_t at, const std::string& file) {
    int line = 1;
    size_t lineStart = 0;
    for (size_t i = 0; i < at && i < text.size(); ++i)
        if (text[i] == '\n') {
            ++line;
            lineStart = i + 1;
        }
    throw ProgramError(file, static_cast<int64_t>(at), line, static_cast<int>(at - lineStart) + 1,
                       "/*", "unterminated /* comment");
}

}  // namespace tetrast::pipeline
