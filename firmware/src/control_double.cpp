/// The control module's explicit instantiations for double (control_instances.inc).
#define LIEACT_INSTANCE_SCALAR double
#include "control_instances.inc"
