/* The registry's list with the toy scheme (toy_scheme.c) added: the standard list and
 * one line. Built with -DGP_SCHEME_LIST="toy/scheme_list.h" (CMakeLists.txt). */
#include "pi/engine/scheme_list.h"
GP_SCHEME_METHOD(gp_pi_method_toy)
