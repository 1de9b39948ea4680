"""The run loop and what watches it: the runner, observers and the events they are given,
the progress bar and the learning figures."""
