/* Private to the case reader: the excitation keys of docs/MODELS.md §8.4 (stiffness as a
 * Fourier series or a table, transmission error, load harmonics; case_excitation.c). */
#ifndef GEARPI_IO_CASE_EXCITATION_H
#define GEARPI_IO_CASE_EXCITATION_H

#include "gearpi/physical.h"
#include "io/case_reader.h"

/* 1 if the model row k is not read for this case: eps (smooth), kappa1, kappa2 and duty
 * (piecewise) when the case gives another stiffness than the model's own. */
int gp_case_excitation_skips(gp_case_reader *r, const gp_case_key *k);

/* 1 if the canonical text leaves out the model row k (the same rows, by m's stiffness). */
int gp_case_excitation_unwritten(const gp_model *m, const gp_case_key *k);

/* Read the excitation keys into c->model (after the model's own rows: omega is known);
 * sc: the scales of [physical] (used only when the case has that section), for a table
 * whose header states physical units. */
gp_status gp_case_read_excitation(gp_case_reader *r, gp_case *c, const gp_physical_scales *sc);

/* The canonical text of the excitation keys of m that are not the defaults (tables inline
 * as stiffness.points / te.points), "key = value" lines; "" when m has none; NULL when out
 * of memory. The caller frees it. */
char *gp_case_excitation_text(const gp_model *m);

#endif
