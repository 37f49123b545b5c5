/* The group /physical of a result file (h5_physical.h; layout in docs/FORMAT.md, "Physical
 * units"): one double attribute per scale of gp_physical_scales (units.h), named with its
 * unit, and two derived ones for the reader's eye (mesh frequency in Hz, input speed in rpm)
 * that the reader does not need. Optional: files without it still read. HDF5 C API 1.10. */
#include "io/h5_physical.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "io/h5_impl.h"

#define TWO_PI 6.283185307179586476925286766559

typedef struct {
    const char *name;
    size_t offset;
    int sign; /* when read: 1 must be > 0, 2 must be >= 0, 0 any finite number */
} scale_attr;

#define SCALE(name, field, sign) {name, offsetof(gp_physical_scales, field), sign}

static const scale_attr attrs[] = {
    SCALE("length_m", length, 1),
    SCALE("time_s", time, 1),
    SCALE("velocity_m_s", velocity, 1),
    SCALE("w0_rad_s", w0, 1),
    SCALE("force_unit_N", force_unit, 1),
    SCALE("stiffness_N_m", stiffness, 1),
    SCALE("mass_kg", mass, 1),
    SCALE("static_force_N", force, 0),
    SCALE("mesh_frequency_rad_s", mesh_frequency, 1),
    SCALE("teeth", teeth, 2),
};
#define N_ATTRS (sizeof attrs / sizeof attrs[0])

static double *field(gp_physical_scales *s, const scale_attr *a) {
    return (double *)((char *)s + a->offset);
}

static int put(hid_t g, const char *name, double v, char *msg, size_t n) {
    if (gp_h5_put_attr(g, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 0, NULL, &v) < 0) {
        snprintf(msg, n, "attribute '%s' of /physical", name);
        return -1;
    }
    return 0;
}

int gp_h5_write_physical(hid_t file, const gp_result *r, char *msg, size_t n) {
    if (n > 0)
        msg[0] = '\0';
    if (!r->has_physical)
        return 0;
    return gp_h5_write_scales(file, &r->physical, msg, n);
}

int gp_h5_write_scales(hid_t file, const gp_physical_scales *scales, char *msg, size_t n) {
    if (n > 0)
        msg[0] = '\0';
    hid_t g = H5Gcreate2(file, "physical", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0) {
        snprintf(msg, n, "group /physical");
        return -1;
    }
    gp_physical_scales s = *scales;
    int bad = 0;
    for (size_t i = 0; !bad && i < N_ATTRS; i++)
        bad = put(g, attrs[i].name, *field(&s, &attrs[i]), msg, n);
    if (!bad)
        bad = put(g, "mesh_frequency_Hz", s.mesh_frequency / TWO_PI, msg, n);
    if (!bad && s.teeth > 0)
        bad = put(g, "input_speed_rpm", 60 * s.mesh_frequency / (TWO_PI * s.teeth), msg, n);
    if (H5Gclose(g) < 0 && !bad) {
        snprintf(msg, n, "group /physical (closing)");
        bad = -1;
    }
    return bad ? -1 : 0;
}

int gp_h5_read_physical(hid_t file, gp_result *r, char *msg, size_t n) {
    int has = 0;
    if (gp_h5_read_scales(file, &r->physical, &has, msg, n) < 0)
        return -1;
    if (has)
        r->has_physical = 1;
    return 0;
}

int gp_h5_read_scales(hid_t file, gp_physical_scales *scales, int *has, char *msg, size_t n) {
    *has = 0;
    if (n > 0)
        msg[0] = '\0';
    if (H5Lexists(file, "physical", H5P_DEFAULT) <= 0)
        return 0;
    hid_t g = H5Gopen2(file, "physical", H5P_DEFAULT);
    if (g < 0) {
        snprintf(msg, n, "cannot open group /physical");
        return -1;
    }
    gp_physical_scales s;
    memset(&s, 0, sizeof s);
    int bad = 0;
    for (size_t i = 0; !bad && i < N_ATTRS; i++) {
        double v = NAN;
        hid_t a = H5Aexists(g, attrs[i].name) > 0 ? H5Aopen(g, attrs[i].name, H5P_DEFAULT) : -1;
        hid_t t = a < 0 ? -1 : H5Aget_type(a);
        if (a < 0 || t < 0 || H5Tget_class(t) != H5T_FLOAT || H5Aread(a, H5T_NATIVE_DOUBLE, &v) < 0)
            bad = 1;
        if (t >= 0)
            H5Tclose(t);
        if (a >= 0)
            H5Aclose(a);
        if (bad) {
            snprintf(msg, n, "attribute '%s' of /physical is missing or not a number",
                     attrs[i].name);
            break;
        }
        if (!isfinite(v) || (attrs[i].sign == 1 && !(v > 0)) || (attrs[i].sign == 2 && v < 0)) {
            snprintf(msg, n, "attribute '%s' of /physical is %.17g, not a scale", attrs[i].name,
                     v);
            bad = 1;
            break;
        }
        *field(&s, &attrs[i]) = v;
    }
    H5Gclose(g);
    if (bad)
        return -1;
    *scales = s;
    *has = 1;
    return 0;
}
