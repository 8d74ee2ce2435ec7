/* Proof that the leaks suppressed in tests/sanitizers/lsan.supp are inside HDF5, not in this
 * project: plain C, no project code. It opens FILE, tries H5Lexists and H5Dopen2 on every dataset
 * name a table has (NAMES, one per line), closes every identifier it got, closes the file and checks that HDF5
 * reports no open identifier. If an identifier were left open it exits 3 at once (_exit: no leak
 * report), so a leak that LeakSanitizer then reports at exit was lost by HDF5 itself.
 * Usage: hdf5_leak_repro FILE NAMES. ctest hdf5_leak_repro.* runs it on each regression input of
 * tests/fuzz/corpus/table_loader/ and passes when LeakSanitizer reports the suppressed stack. */
#include <hdf5.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: hdf5_leak_repro FILE NAMES\n");
    return 2;
  }
  setvbuf(stdout, NULL, _IONBF, 0);
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
  hid_t file = H5Fopen(argv[1], H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) {
    printf("%s: not opened\n", argv[1]);
    return 0;
  }
  FILE* names = fopen(argv[2], "r");
  if (names == NULL) {
    perror(argv[2]);
    _exit(2);
  }
  char line[512];
  int failed = 0;
  while (fgets(line, sizeof line, names) != NULL) {
    line[strcspn(line, "\n")] = '\0';
    if (line[0] == '\0') continue;
    (void)H5Lexists(file, line, H5P_DEFAULT); /* as the loader does before opening */
    hid_t ds = H5Dopen2(file, line, H5P_DEFAULT);
    if (ds < 0) {
      ++failed;
    } else if (H5Dclose(ds) < 0) {
      printf("H5Dclose(%s) failed\n", line);
      _exit(3);
    }
  }
  fclose(names);
  if (H5Fclose(file) < 0) {
    printf("H5Fclose failed\n");
    _exit(3);
  }
  ssize_t open = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
  printf("%d dataset opens failed; every identifier closed; open identifiers: %ld\n", failed, (long)open);
  if (open != 0) _exit(3);
  H5close();
  return 0;
}
