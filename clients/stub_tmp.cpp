int serveCommand(int, char**) { return 1; } int workerCommand(int, char**) { return 1; }
