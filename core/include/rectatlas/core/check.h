// Always-on invariant checks (pbrt-v4 style): a failed check is a bug in rectatlas, not bad input.
// RA_CHECK_EQ(a, b) prints both operands and aborts; RA_DCHECK* vanish in release builds.
// Bad input is reported with the typed exceptions of errors.h instead.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

namespace rectatlas::core::detail {

[[noreturn]] inline void checkFailed(const char* file, int line, const std::string& what) {
  std::fprintf(stderr, "rectatlas: internal check failed at %s:%d: %s\n", file, line, what.c_str());
  std::fflush(stderr);
  std::abort();
}

template <typename A, typename B>
std::string describeOperands(const char* expr, const A& a, const B& b) {
  std::ostringstream s;
  s << expr << " (" << a << " vs " << b << ")";
  return s.str();
}

}  // namespace rectatlas::core::detail

#define RA_CHECK(cond)                                                            \
  do {                                                                            \
    if (!(cond)) ::rectatlas::core::detail::checkFailed(__FILE__, __LINE__, #cond); \
  } while (0)

#define RA_CHECK_OP(a, b, op)                                                              \
  do {                                                                                     \
    const auto& raA_ = (a);                                                                \
    const auto& raB_ = (b);                                                                \
    if (!(raA_ op raB_))                                                                   \
      ::rectatlas::core::detail::checkFailed(                                              \
          __FILE__, __LINE__,                                                              \
          ::rectatlas::core::detail::describeOperands(#a " " #op " " #b, raA_, raB_));     \
  } while (0)

#define RA_CHECK_EQ(a, b) RA_CHECK_OP(a, b, ==)
#define RA_CHECK_NE(a, b) RA_CHECK_OP(a, b, !=)
#define RA_CHECK_LT(a, b) RA_CHECK_OP(a, b, <)
#define RA_CHECK_LE(a, b) RA_CHECK_OP(a, b, <=)
#define RA_CHECK_GT(a, b) RA_CHECK_OP(a, b, >)
#define RA_CHECK_GE(a, b) RA_CHECK_OP(a, b, >=)

#ifdef NDEBUG
#define RA_DCHECK(cond) \
  do {                  \
  } while (0)
#define RA_DCHECK_EQ(a, b) RA_DCHECK(true)
#define RA_DCHECK_LT(a, b) RA_DCHECK(true)
#else
#define RA_DCHECK(cond) RA_CHECK(cond)
#define RA_DCHECK_EQ(a, b) RA_CHECK_EQ(a, b)
#define RA_DCHECK_LT(a, b) RA_CHECK_LT(a, b)
#endif
