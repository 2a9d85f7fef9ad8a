/// The wire module's explicit instantiations for float (wire_instances.inc).
#define LIEACT_INSTANCE_SCALAR float
#include "wire_instances.inc"
