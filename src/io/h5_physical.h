/* The physical scales of a result file (docs/FORMAT.md, "Physical units"): the group
 * /physical, written by h5_write.c and read by h5_read.c through these two calls. Private
 * to src/io. */
#ifndef GEARPI_IO_H5_PHYSICAL_H
#define GEARPI_IO_H5_PHYSICAL_H

#include <stddef.h>

#include <hdf5.h>

#include "gearpi/result.h"
#include "gearpi/units.h"

/* The same group for any result (the d-dimensional results of nd_h5.c too): write the
 * scales s into file's /physical; read them into *s when the file has the group (*has = 1;
 * else *has = 0 and *s untouched). Return 0, or -1 with what failed in msg. */
int gp_h5_write_scales(hid_t file, const gp_physical_scales *s, char *msg, size_t n);
int gp_h5_read_scales(hid_t file, gp_physical_scales *s, int *has, char *msg, size_t n);

/* Write /physical into file when r->has_physical. Returns 0, or -1 with what failed in msg
 * (n bytes). */
int gp_h5_write_physical(hid_t file, const gp_result *r, char *msg, size_t n);

/* Read /physical into r->physical (has_physical = 1) when the file has it; a file without
 * it (written before the group existed, or from a dimensionless case) leaves has_physical
 * 0. Returns 0, or -1 with the reason in msg. */
int gp_h5_read_physical(hid_t file, gp_result *r, char *msg, size_t n);

#endif
