tests/test_optim: tests/test_optim.c tests/check.h include/cs_friction.h \
 include/cs_model.h include/cs_status.h include/cs_optim.h \
 include/cs_study.h include/cs_params.h include/cs_record.h \
 include/cs_csv.h include/cs_rig.h include/cs_csv.h include/cs_record.h \
 include/cs_sys.h include/cs_timeseries.h include/cs_data.h \
 include/cs_rig.h include/cs_rng.h include/cs_sim.h include/cs_metrics.h
tests/check.h:
include/cs_friction.h:
include/cs_model.h:
include/cs_status.h:
include/cs_optim.h:
include/cs_study.h:
include/cs_params.h:
include/cs_record.h:
include/cs_csv.h:
include/cs_rig.h:
include/cs_csv.h:
include/cs_record.h:
include/cs_sys.h:
include/cs_timeseries.h:
include/cs_data.h:
include/cs_rig.h:
include/cs_rng.h:
include/cs_sim.h:
include/cs_metrics.h:
