/// The kinematics module's explicit instantiations for double (kinematics_instances.inc).
#define LIEACT_INSTANCE_SCALAR double
#include "kinematics_instances.inc"
