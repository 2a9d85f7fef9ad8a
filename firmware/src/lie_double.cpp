/// The lie module's explicit instantiations for double (lie_instances.inc).
#define LIEACT_INSTANCE_SCALAR double
#include "lie_instances.inc"
