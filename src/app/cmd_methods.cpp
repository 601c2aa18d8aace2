// mdlc methods: the factory table, with each method's options.
#include <iostream>

#include "app/commands.h"
#include "app/integrators.h"

namespace mdlc::app {

Command addMethodsCommand(CLI::App& parent) {
    Command c;
    c.app = parent.add_subcommand("methods", "list the available integrators and their options");
    c.run = [] {
        for (const auto& m : methodTable().all()) {
            std::cout << m.name << "\t" << m.description << "\n";
            for (const auto& o : m.options)
                std::cout << "\t--" << o.name << " (" << o.domain() << ", default "
                          << integrator::OptionSpec::format(o.defaultValue) << ")\n";
            for (const auto& a : m.aovs)
                std::cout << "\t--aov " << a.name << ": " << a.help << "\n";
        }
        return 0;
    };
    return c;
}

}  // namespace mdlc::app
