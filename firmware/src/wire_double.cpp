/// The wire module's explicit instantiations for double (wire_instances.inc).
#define LIEACT_INSTANCE_SCALAR double
#include "wire_instances.inc"
