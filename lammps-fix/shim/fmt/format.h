// Compatibility shim: makes the packaged LAMMPS 29Sep2021 headers compile against Debian's fmt 9.
//
// liblammps-dev ships pointers.h/utils.h/error.h that include "fmt/format.h" but no fmt headers; the
// library itself was built with LAMMPS's bundled fmt 7 (namespace fmt::v7_lmp). fmt 9 removed
// fmt::make_args_checked, which the inline templates of those headers name. This file sits first on the
// include path of the targets that include LAMMPS headers (and only those), pulls in the system fmt and
// provides that one function. The formatting templates (error->all(FLERR, "{}", x), utils::logmesg(lmp,
// "{}", x)) still must never be called: they would reference fmt::v9 symbols that liblammps does not
// export. Always pass a ready std::string. See docs/LAMMPS.md.
#pragma once
#include_next <fmt/format.h>

namespace fmt {
template <typename... Args, typename S>
inline auto make_args_checked(const S & /*format*/, const Args &...args)
{
  return fmt::make_format_args(args...);
}
}  // namespace fmt
