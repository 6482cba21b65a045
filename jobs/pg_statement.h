// Internal to jobs/: libpq behind a few types for the PostgreSQL job store: statements with
// parameters only (never SQL built from input), their results, transactions, connections.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

typedef struct pg_conn PGconn;
typedef struct pg_result PGresult;

namespace gpm::jobs::pg {

// A double as text that reads back exactly.
std::string num(double v);
// Text PostgreSQL refuses: NUL bytes and invalid UTF-8 (replaced, like the JSON replies do).
std::string pgText(const std::string& s);

// One statement's parameters: text values (or NULL), optionally one binary (bytea) value.
struct Params {
    std::vector<std::string> values;
    std::vector<bool> isNull, isBinary;
    Params& text(const std::string& s);
    Params& nullable(const std::string& s) {
        text(s);
        isNull.back() = s.empty();
        return *this;
    }
    Params& real(double v);
    Params& integer(int64_t v) { return text(std::to_string(v)); }
    Params& bytes(const std::string& s) {
        values.push_back(s);
        isNull.push_back(false);
        isBinary.push_back(true);
        return *this;
    }
};

class Result {
public:
    explicit Result(PGresult* r) : m_r(r) {}
    ~Result();
    Result(const Result&) = delete;
    Result(Result&& o) noexcept : m_r(o.m_r) { o.m_r = nullptr; }
    int rows() const;
    int affected() const;
    std::string text(int row, int col) const;
    double real(int row, int col) const;
    int64_t integer(int row, int col) const;
    bool boolean(int row, int col) const;

private:
    PGresult* m_r;
};

// Runs one statement; throws std::runtime_error with the server's message.
Result run(PGconn* c, const std::string& sql, const Params& p = {}, bool binaryResult = false);
void runPlain(PGconn* c, const char* sql);

// Rolls back unless committed.
class Tx {
public:
    explicit Tx(PGconn* c);
    ~Tx();
    void commit();

private:
    PGconn* m_c;
    bool m_done = false;
};

// Throws std::runtime_error when the server is unreachable.
PGconn* connect(const std::string& url);

struct Conn {
    PGconn* c;
    explicit Conn(const std::string& url);
    ~Conn();
};

} // namespace gpm::jobs::pg
