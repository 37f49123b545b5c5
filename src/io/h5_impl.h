/* Private helpers of the HDF5 writer and reader (h5_write.c, h5_read.c):
 * silencing HDF5's automatic error printing for the length of one call, turning
 * its error stack into a message, and the file-access properties both use. */
#ifndef GEARPI_IO_H5_IMPL_H
#define GEARPI_IO_H5_IMPL_H

#include <stddef.h>

#include <hdf5.h>

#include "gearpi/error.h"

/* Value of the root attribute "format". */
#define GP_H5_FORMAT_NAME "gearpi-result"

/* Column names of the /moments table, in order. */
#define GP_H5_MOMENT_COLUMNS 10
extern const char *const gp_h5_moment_columns[GP_H5_MOMENT_COLUMNS];

/* HDF5's automatic error handler, saved while it is switched off. */
typedef struct gp_h5_quiet {
    H5E_auto2_t func;
    void *data;
} gp_h5_quiet;

/* Switch HDF5's error printing off (saving the handler in q) / restore it. */
void gp_h5_quiet_begin(gp_h5_quiet *q);
void gp_h5_quiet_end(const gp_h5_quiet *q);

/* Copy the most specific description on HDF5's error stack into buf (n bytes,
 * "" if the stack is empty) and clear the stack. */
void gp_h5_take_message(char *buf, size_t n);

/* File-access properties: strong close degree, and the earliest file format (readable
 * by every HDF5 since 1.8; HDF5 1.10.8 takes broken file images of the 1.8 format:
 * wrong superblock checksum). Close with H5Pclose; < 0 on error. */
hid_t gp_h5_file_access(void);

/* Write n bytes to the file path, flushed to disk (fsync): a new file (replace 0: it must
 * not exist) or one truncated first (replace 1). Returns 0, or an errno value after
 * removing what was created. The file images of results, checkpoints and sweeps go to
 * disk through it (then renamed into place by the caller). */
int gp_h5_write_file(const char *path, const unsigned char *data, size_t n, int replace);

/* Create attribute name on loc with file type ftype and write value (memory type mtype):
 * a scalar (rank 0) or an array of dims. Returns a negative value on any failure (nothing
 * is left open); the writers record the failure in their own state. */
herr_t gp_h5_put_attr(hid_t loc, const char *name, hid_t ftype, hid_t mtype, int rank,
                      const hsize_t *dims, const void *value);

/* State of one validating read: the file (for messages), what it is ("checkpoint " or ""),
 * the caller's error, and the first failure (later ones are dropped). */
typedef struct gp_h5_reader {
    const char *path;
    const char *what;
    gp_error *err;
    int failed;
    gp_status status;
} gp_h5_reader;

/* Record the first failure as "cannot read WHAT'PATH': ITEM (HDF5: ...)", taking HDF5's
 * message off its error stack; no-op once rd has failed. */
void gp_h5_fail(gp_h5_reader *rd, gp_status st, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Read the HDF5 file path (what: "checkpoint " or "", for messages) into ctx (size bytes,
 * zeroed first): check it is readable and HDF5, open it read-only with HDF5's printing off,
 * call read(rd, file, ctx), close. Returns GP_OK, or the first failure (message in err)
 * after release(ctx) has freed what the read allocated. */
gp_status gp_h5_read_file(const char *path, const char *what,
                          void (*read)(gp_h5_reader *rd, hid_t file, void *ctx), void *ctx,
                          size_t size, void (*release)(void *ctx), gp_error *err);

/* Open group name of loc (shown as `shown` in messages: "group SHOWN is missing");
 * close with H5Gclose; < 0 on failure (recorded in rd) or when rd has failed already. */
hid_t gp_h5_open_group(gp_h5_reader *rd, hid_t loc, const char *name, const char *shown);

/* Close each of the n ids that is >= 0, in order, with the close of its kind (datatype,
 * dataspace, dataset, attribute, group or property list); ids < 0 are skipped. */
void gp_h5_close_ids(const hid_t *ids, int n);

/* Read the fixed-length string of size bytes held by attribute a or, if a < 0, dataset d,
 * through the memory string type mt (resized here; mt < 0 fails the read). Returns a new
 * malloc'ed NUL-terminated string, or NULL with *nomem 1 if memory ran out (else 0). */
char *gp_h5_read_fixed_string(hid_t a, hid_t d, hid_t mt, size_t size, int *nomem);

/* A fixed-length, NUL-terminated string type of size bytes (close with H5Tclose; < 0 on
 * error): UTF-8 with cset H5T_CSET_UTF8; with H5T_CSET_ASCII, H5T_C_S1's own character set. */
hid_t gp_h5_string_type(size_t size, H5T_cset_t cset);

/* Create dataset name of loc, file type ftype, shape dims (rank 0: a scalar), creation
 * properties dcpl (H5P_DEFAULT or a list), and write data (memory type mtype; not read when
 * the dataset has no elements). Returns a negative value on any failure (nothing is left
 * open); the writers record the failure in their own state. */
herr_t gp_h5_put_dset(hid_t loc, const char *name, hid_t ftype, hid_t mtype, int rank,
                      const hsize_t *dims, hid_t dcpl, const void *data);

/* The n strings s as one block for a fixed-length string array: *size is the longest
 * length + 1, string i starts at i * *size, NUL-padded. malloc'ed; NULL if out of memory. */
char *gp_h5_pack_strings(const char *const *s, size_t n, size_t *size);

/* Create the HDF5 file name in memory only (core driver, no backing store, the access
 * properties of gp_h5_file_access), to take its image with H5Fget_file_image. Close with
 * H5Fclose; < 0 on error. */
hid_t gp_h5_create_image(const char *name);

/* The temporary beside path that a file image is written to first: "PATH.tmp.<pid>",
 * malloc'ed; NULL if out of memory. */
char *gp_h5_temp_name(const char *path);

/* Put the file image (size bytes) at path atomically: write it, flushed, to the new file
 * tmp, then rename tmp onto path; tmp is removed on failure. what: "checkpoint " or "",
 * for the messages ("cannot write WHAT'PATH': writing 'TMP': ..."). */
gp_status gp_h5_put_image(const char *path, const char *tmp, const char *what,
                          const unsigned char *image, size_t size, gp_error *err);

/* Longest case text stored as the root attribute "case" (the earliest format keeps
 * attributes in the object header, below 64 KiB); a longer one is the dataset /case. */
#define GP_H5_CASE_ATTR_MAX 32768

#endif
