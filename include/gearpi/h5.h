/* The HDF5 result file: one layout for path integration and Monte Carlo
 * (docs/FORMAT.md). Writing is atomic (a temporary beside the target, then
 * rename); reading validates every item it reads. Uses the HDF5 C library
 * (1.10, file format of 1.8, readable by h5py). HDF5's own error printing is
 * switched off during each call and restored afterwards; its most specific
 * message is copied into err. */
#ifndef GEARPI_H5_H
#define GEARPI_H5_H

#include "gearpi/error.h"
#include "gearpi/result.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

/* Version of the layout written (root attribute format_version). */
#define GP_H5_FORMAT_VERSION 1

/* Write r to path: first to "path.tmp.<pid>", renamed onto path only when complete
 * (an existing file is replaced only on success; on any error nothing is left).
 * r is not modified. GP_ERR_INVALID for an inconsistent result, GP_ERR_IO otherwise. */
gp_status gp_result_write_h5(const gp_result *r, const char *path, gp_error *err);

/* Read a result written by gp_result_write_h5 into *r (allocated here: free with
 * gp_result_free). On error *r is left empty and err names the file and the item. */
gp_status gp_result_read_h5(const char *path, gp_result *r, gp_error *err);

GP_END_DECLS

#endif
