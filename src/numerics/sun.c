/* sun.c - the SUNDIALS glue shared by the crane's CVODE (cvode.c) and the
 * rig's (rig_sim.c): a context, and CVODE's messages kept, not printed, on
 * SUNDIALS 6 and 7. */
#include "sun_impl.h"

#include <stdio.h>

#if SUNDIALS_VERSION_MAJOR >= 7
static void keep_message(int line, const char *function, const char *file, const char *msg, SUNErrCode code,
                         void *user, SUNContext ctx) {
  csSunMsg *m = user;
  (void)line, (void)file, (void)code, (void)ctx;
  snprintf(m->buf, m->size, "%s: %s", function, msg);
}
#else
static void keep_message(int code, const char *module, const char *function, char *msg, void *user) {
  csSunMsg *m = user;
  (void)code, (void)module;
  snprintf(m->buf, m->size, "%s: %s", function, msg);
}
#endif

int cs_sun_context(SUNContext *ctx, csSunMsg *m) {
  if (SUNContext_Create(CS_SUN_COMM_NULL, ctx) != 0) return -1;
#if SUNDIALS_VERSION_MAJOR >= 7
  SUNContext_ClearErrHandlers(*ctx); /* no printing: the messages go to m */
  SUNContext_PushErrHandler(*ctx, keep_message, m);
#else
  (void)m;
#endif
  return 0;
}

int cs_sun_cvode_errors(void *mem, csSunMsg *m) {
#if SUNDIALS_VERSION_MAJOR < 7
  return CVodeSetErrHandlerFn(mem, keep_message, m);
#else
  (void)mem, (void)m;
  return CV_SUCCESS;
#endif
}
