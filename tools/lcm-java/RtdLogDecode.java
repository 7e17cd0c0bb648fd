// RtdLogDecode LOG - decode every event of an LCM log the way lcm-spy does: the class is found
// by its fingerprint among the LCM types on the class path (lcm.spy.LCMTypeDatabase, the same
// lookup lcm-spy makes), then constructed from the bytes. Prints, per channel, the type and the
// number of events decoded and not decoded; exits 1 if any event of a channel named RTD_*
// could not be decoded. Shows that lcm-spy, given build/lcm/rtd-lcm-types.jar, decodes our
// types (lcm-spy itself needs a display).
import java.io.EOFException;
import java.util.TreeMap;

public class RtdLogDecode {
    static final String HELP = String.join("\n",
        "usage: java -cp build/lcm/rtd-lcm-types.jar:/usr/share/java/lcm.jar RtdLogDecode LOG",
        "       RtdLogDecode -h | --help",
        "Decodes every event of an LCM log (lcm-logger's file) the way lcm-spy does: the class is found by",
        "its fingerprint among the LCM types on the class path (lcm.spy.LCMTypeDatabase), then constructed",
        "from the bytes. Prints per channel the type and the events decoded and not decoded (make test-lcm,",
        "tools/lcm-test-run, runs it on the closed-loop test's log).",
        "  -h, --help  this text",
        "Exit status: 0 every event of the RTD_* channels decoded; 1 one did not, or the log has none;",
        "2 a usage error.",
        "");

    public static void main(String[] args) throws Exception {
        if (args.length >= 1 && (args[0].equals("--help") || args[0].equals("-h"))) {
            System.out.print(HELP);
            System.exit(0);
        }
        if (args.length >= 1 && args[0].startsWith("-")) {
            System.err.println("RtdLogDecode: unknown option '" + args[0] + "' (RtdLogDecode --help)");
            System.exit(2);
        }
        if (args.length != 1) {
            System.err.println("RtdLogDecode: one LOG is required (RtdLogDecode --help)");
            System.exit(2);
        }
        lcm.spy.LCMTypeDatabase db = new lcm.spy.LCMTypeDatabase();
        lcm.logging.Log log = new lcm.logging.Log(args[0], "r");
        TreeMap<String, long[]> counts = new TreeMap<>();
        TreeMap<String, String> types = new TreeMap<>();
        for (;;) {
            lcm.logging.Log.Event ev;
            try {
                ev = log.readNext();
            } catch (EOFException e) {
                break;
            }
            long[] c = counts.computeIfAbsent(ev.channel, k -> new long[2]);
            long fp = 0;
            for (int i = 0; i < 8 && i < ev.data.length; i++)
                fp = (fp << 8) | (ev.data[i] & 0xff);
            Class<?> cls = db.getClassByFingerprint(fp);
            try {
                if (cls == null)
                    throw new Exception("no type with this fingerprint");
                Object o = cls.getConstructor(byte[].class).newInstance((Object) ev.data);
                types.put(ev.channel, o.getClass().getName());
                c[0]++;
            } catch (Exception e) {
                c[1]++;
            }
        }
        int bad = 0;
        for (String ch : counts.keySet()) {
            long[] c = counts.get(ch);
            System.out.printf("%s: %s, %d decoded, %d not decoded%n", ch, types.getOrDefault(ch, "?"), c[0], c[1]);
            if (ch.startsWith("RTD_") && (c[1] > 0 || c[0] == 0))
                bad++;
        }
        System.exit(bad == 0 && !counts.isEmpty() ? 0 : 1);
    }
}
