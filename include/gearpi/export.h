/* The linkage of the public API, used by every header of include/gearpi/:
 *
 *     #include "gearpi/export.h"
 *     GP_BEGIN_DECLS
 *     ... declarations ...
 *     GP_END_DECLS
 *
 * The declarations between the two have C linkage in C++ (extern "C") and default
 * visibility: the library is compiled with -fvisibility=hidden, so that its shared form
 * exports the functions of these headers and nothing of src/. */
#ifndef GEARPI_EXPORT_H
#define GEARPI_EXPORT_H

#ifdef __cplusplus
#define GP_EXTERN_C_BEGIN extern "C" {
#define GP_EXTERN_C_END }
#else
#define GP_EXTERN_C_BEGIN
#define GP_EXTERN_C_END
#endif

#if defined(__GNUC__) || defined(__clang__)
#define GP_VISIBILITY_PUSH _Pragma("GCC visibility push(default)")
#define GP_VISIBILITY_POP _Pragma("GCC visibility pop")
#else
#define GP_VISIBILITY_PUSH
#define GP_VISIBILITY_POP
#endif

#define GP_BEGIN_DECLS GP_EXTERN_C_BEGIN GP_VISIBILITY_PUSH
#define GP_END_DECLS GP_VISIBILITY_POP GP_EXTERN_C_END

#endif
