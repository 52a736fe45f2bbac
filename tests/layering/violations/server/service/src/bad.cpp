#include "mhg/train/deform_trainer.h"  // serving must not reach training
