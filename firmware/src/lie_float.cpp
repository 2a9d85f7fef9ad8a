/// The lie module's explicit instantiations for float (lie_instances.inc).
#define LIEACT_INSTANCE_SCALAR float
#include "lie_instances.inc"
