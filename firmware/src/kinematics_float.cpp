/// The kinematics module's explicit instantiations for float (kinematics_instances.inc).
#define LIEACT_INSTANCE_SCALAR float
#include "kinematics_instances.inc"
