// Temporary placeholder; replaced by the real command line.
int runCli(int, char**) { return 0; }
