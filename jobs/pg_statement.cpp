// libpq statements, results, transactions and connections for the PostgreSQL job store.
#include "jobs/pg_statement.h"

#include <libpq-fe.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace gpm::jobs::pg {

std::string num(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

// Text PostgreSQL refuses: NUL bytes and invalid UTF-8 (replaced, like the JSON replies do).
std::string pgText(const std::string& s) {
    std::string out;
    out.reserve(s.size());
    size_t i = 0;
    while (i < s.size()) {
        unsigned char c = s[i];
        size_t n = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
        bool ok = n > 0 && i + n <= s.size() && c != 0;
        for (size_t k = 1; ok && k < n; ++k) ok = (static_cast<unsigned char>(s[i + k]) >> 6) == 2;
        if (ok) {
            out.append(s, i, n);
            i += n;
        } else {
            out += "\xEF\xBF\xBD";
            ++i;
        }
    }
    return out;
}

Params& Params::text(const std::string& s) {
    values.push_back(pgText(s));
    isNull.push_back(false);
    isBinary.push_back(false);
    return *this;
}

Params& Params::real(double v) {
    return text(num(v));
}

Result::~Result() {
    PQclear(m_r);
}
int Result::rows() const {
    return PQntuples(m_r);
}
int Result::affected() const {
    return std::atoi(PQcmdTuples(m_r));
}
std::string Result::text(int row, int col) const {
    return std::string(PQgetvalue(m_r, row, col), size_t(PQgetlength(m_r, row, col)));
}
double Result::real(int row, int col) const {
    return std::strtod(PQgetvalue(m_r, row, col), nullptr);
}
int64_t Result::integer(int row, int col) const {
    return std::strtoll(PQgetvalue(m_r, row, col), nullptr, 10);
}
bool Result::boolean(int row, int col) const {
    return PQgetvalue(m_r, row, col)[0] == 't';
}

Result run(PGconn* c, const std::string& sql, const Params& p, bool binaryResult) {
    std::vector<const char*> values;
    std::vector<int> lengths, formats;
    for (size_t i = 0; i < p.values.size(); ++i) {
        values.push_back(p.isNull[i] ? nullptr : p.values[i].data());
        lengths.push_back(int(p.values[i].size()));
        formats.push_back(p.isBinary[i] ? 1 : 0);
    }
    PGresult* r = PQexecParams(c, sql.c_str(), int(values.size()), nullptr, values.data(),
                               lengths.data(), formats.data(), binaryResult ? 1 : 0);
    ExecStatusType st = PQresultStatus(r);
    if (st != PGRES_COMMAND_OK && st != PGRES_TUPLES_OK) {
        std::string msg = r ? PQresultErrorMessage(r) : PQerrorMessage(c);
        PQclear(r);
        while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
        throw std::runtime_error("postgresql: " + msg);
    }
    return Result(r);
}

void runPlain(PGconn* c, const char* sql) {
    PGresult* r = PQexec(c, sql);
    ExecStatusType st = PQresultStatus(r);
    if (st != PGRES_COMMAND_OK && st != PGRES_TUPLES_OK) {
        std::string msg = PQresultErrorMessage(r);
        PQclear(r);
        throw std::runtime_error("postgresql: " + msg);
    }
    PQclear(r);
}

Tx::Tx(PGconn* c) : m_c(c) {
    runPlain(c, "BEGIN");
}
Tx::~Tx() {
    if (!m_done) PQclear(PQexec(m_c, "ROLLBACK"));
}
void Tx::commit() {
    runPlain(m_c, "COMMIT");
    m_done = true;
}

PGconn* connect(const std::string& url) {
    PGconn* c = PQconnectdb(url.c_str());
    if (PQstatus(c) != CONNECTION_OK) {
        std::string msg = PQerrorMessage(c);
        PQfinish(c);
        while (!msg.empty() && msg.back() == '\n') msg.pop_back();
        throw std::runtime_error("cannot connect to the job store: " + msg);
    }
    // Notices (e.g. "relation already exists") are not errors for us.
    PQsetNoticeProcessor(
        c, [](void*, const char*) {}, nullptr);
    return c;
}

Conn::Conn(const std::string& url) : c(connect(url)) {}
Conn::~Conn() {
    PQfinish(c);
}

} // namespace gpm::jobs::pg
