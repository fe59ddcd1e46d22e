// Tokenizer shared by the GPU program assemblers (NV_vertex_program 1.0/1.1, VSP1.0,
// ARB_vertex_program, ARB_fragment_program) and the nvparse scripts (!!RC1.0, !!TS1.0).
// Follows the common lexical rules of those specs: `#` comments to end of line, whitespace =
// space/tab/CR/LF, identifiers [A-Za-z_$][A-Za-z0-9_$]*, decimal numbers with optional
// fraction and exponent, and single character punctuation.  Every token carries byte offset,
// 1-based line and column so load errors can say exactly where and what.  readStatements is
// the statement loop (OPTIONs, statements, END) the assemblers share.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "core/error.h"

namespace tetrast::pipeline {

// A program that fails to load.  what() is "FILE:LINE: column C: message (at 'TOKEN')".
// position() is the GL_PROGRAM_ERROR_POSITION value: the byte offset of the offending token,
// or the program length for faults only detectable after a full scan.
class ProgramError : public InputError {
  public:
    ProgramError(const std::string& file, int64_t position, int line, int column, std::string token,
                 const std::string& message);
    int64_t position() const { return position_; }
    int line() const { return line_; }
    int column() const { return column_; }
    const std::string& token() const { return token_; }
    const std::string& reason() const { return reason_; }

  private:
    int64_t position_;
    int line_, column_;
    std::string token_;
    std::string reason_;
};

enum class TokenKind : uint8_t { Identifier, Number, Punct, EndOfInput };

struct Token {
    TokenKind kind = TokenKind::EndOfInput;
    std::string_view text;  // view into the source
    int64_t offset = 0;     // byte offset from the start of the source
    int line = 1;
    int column = 1;

    bool is(char punct) const {
        return kind == TokenKind::Punct && text.size() == 1 && text[0] == punct;
    }
    bool is(std::string_view ident) const { return kind == TokenKind::Identifier && text == ident; }
};

class ProgramLexer {
  public:
    // Lexes `source` starting at byte `start` (after the header the caller checked).
    ProgramLexer(std::string_view source, std::string fileName, size_t start = 0);

    const Token& peek() const { return current_; }
    Token next();
    // Consumes the punctuation / identifier if it is next.
    bool accept(char punct);
    bool accept(std::string_view ident);
    Token expect(char punct, std::string_view what);
    Token expectIdentifier(std::string_view what);

    // Throws ProgramError at `at`.
    [[noreturn]] void fail(const Token& at, const std::string& message) const;
    // Throws ProgramError for a fault found after the whole program was read
    // (position = source length, location = the end of the text).
    [[noreturn]] void failAtEnd(const Token& near, const std::string& message) const;

    std::string_view source() const { return source_; }
    const std::string& fileName() const { return file_; }
    // True if `b` starts right where `a` ends (e.g. the two dots of "..").
    static bool adjacent(const Token& a, const Token& b) {
        return a.offset + static_cast<int64_t>(a.text.size()) == b.offset;
    }

  private:
    Token scan();
    std::string_view source_;
    std::string file_;
    size_t pos_;
    int line_ = 1;
    size_t lineStart_ = 0;
    Token current_;
};

// Text of a token for messages ("end of input" at the end).
std::string describe(const Token& t);

// The statement loop of the assembly languages (!!ARBvp1.0, !!ARBfp1.0, !!VP1.x, !!VSP1.0):
// statements up to END, OPTION statements only before every other statement, nothing after
// END.  option() parses an OPTION statement (the next token is OPTION); statement(first) any
// other statement (first: a copy of its first token, not yet consumed).  lateOption is the
// message for an OPTION after another statement.  Returns the END token.
template <class Option, class Statement>
Token readStatements(ProgramLexer& lex, const char* lateOption, Option&& option,
                     Statement&& statement) {
    bool statements = false;
    for (;;) {
        const Token t = lex.peek();
        if (t.kind == TokenKind::EndOfInput) lex.fail(t, "missing END");
        if (t.is("END")) {
            const Token end = lex.next();
            if (lex.peek().kind != TokenKind::EndOfInput) lex.fail(lex.peek(), "text after END");
            return end;
        }
        if (t.is("OPTION")) {
            if (statements) lex.fail(t, lateOption);
            option();
            continue;
        }
        statements = true;
        statement(t);
    }
}

// The nvparse script languages (!!TS1.0, !!RC1.0) also take `// …` and `/* … */` comments:
// replaces them by spaces, keeping newlines so line and column positions stay valid. Returns
// the offset of an unterminated `/*`, or npos.
size_t blankCComments(std::string& s);
// Throws the ProgramError for an unterminated `/*` at byte `at` of `text`.
[[noreturn]] void failUnterminatedComment(std::string_view text, size_t at,
                                          const std::string& file);

}  // namespace tetrast::pipeline
