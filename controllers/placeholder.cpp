// replaced by the optimizers
