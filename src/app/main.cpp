// The mdlc program: a thin shell over the libraries (all logic is in cli.cpp and below).
int runCli(int argc, char** argv);
int main(int argc, char** argv) {
    return runCli(argc, argv);
}
