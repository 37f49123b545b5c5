/* The list of path-integration schemes, one line each, read by the registry (schemes.c) as
 * an X-macro: GP_SCHEME_METHOD(m) names a method with its own discretisation (method.h),
 * GP_SCHEME_SOURCE(s) a source scheme on the Gauss–Legendre grid (source_scheme.h), each
 * a const table defined in its own file. The first line is the default scheme (of the case
 * file and of gp_pi_opts_default).
 * Adding a scheme is adding its file and one line here. No include guard: read twice. */
GP_SCHEME_METHOD(gp_pi_method_spline)
GP_SCHEME_SOURCE(gp_source_scheme_closed_form)
GP_SCHEME_SOURCE(gp_source_scheme_closure)
GP_SCHEME_SOURCE(gp_source_scheme_degenerate)
GP_SCHEME_METHOD(gp_pi_method_split)
