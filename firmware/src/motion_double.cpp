/// The motion module's explicit instantiations for double (motion_instances.inc).
#define LIEACT_INSTANCE_SCALAR double
#include "motion_instances.inc"
