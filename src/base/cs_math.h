/* cs_math.h - the one pi of cranesim: C11 with _POSIX_C_SOURCE (the build's
 * dialect) has no M_PI, and the digits are written here only. */
#ifndef CS_MATH_H
#define CS_MATH_H

#define CS_PI 3.14159265358979323846

#endif
