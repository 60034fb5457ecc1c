/* sun_impl.h - the SUNDIALS glue that the crane's integrator (cvode.c) and
 * the rig's (rig_sim.c) share: the SUNDIALS 6 / 7 differences and CVODE's
 * error messages kept instead of printed. */
#ifndef CS_SUN_IMPL_H
#define CS_SUN_IMPL_H

#include <stddef.h>

#include <cvode/cvode.h>
#include <sundials/sundials_config.h>
#include <sundials/sundials_context.h>

/* SUNDIALS 7 removed sunrealtype, the error-handler setters and the module
 * error codes; 6 is Debian 12's */
#if SUNDIALS_VERSION_MAJOR >= 7
#define CS_SUN_COMM_NULL SUN_COMM_NULL
#define CS_SUN_OK SUN_SUCCESS
#define CS_SUN_OP_FAIL SUN_ERR_OP_FAIL
#else
#define CS_SUN_COMM_NULL NULL
#define CS_SUN_OK 0
#define CS_SUN_OP_FAIL SUNMAT_OPERATION_FAIL
#endif

/* where CVODE's last message goes ("function: message"), kept by its owner */
typedef struct {
  char *buf;
  size_t size;
} csSunMsg;

/* a context whose errors go to *m (SUNDIALS 7; 6 sets them per CVODE
 * memory, cs_sun_cvode_errors); 0 on success */
int cs_sun_context(SUNContext *ctx, csSunMsg *m);
/* CVODE memory mem's errors to *m (SUNDIALS 6; nothing to do on 7);
 * CV_SUCCESS or CVODE's flag */
int cs_sun_cvode_errors(void *mem, csSunMsg *m);

#endif
